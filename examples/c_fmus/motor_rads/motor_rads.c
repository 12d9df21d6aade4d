/* The rotor-speed lag of ../motor in rad/s: the same first-order dynamics (motor.c is unit-free),
 * described with rad/s inputs and outputs, so that driving the plant's rpm inputs needs a conversion.
 */
#include "../motor/motor.c"
