"""A Python host with nothing but the standard library: instantiates an extracted FMI 2.0 FMU through ctypes.

usage: python ctypes_host.py BINARY RESOURCE_URI GUID

Prints what the FMU logged, then "instantiated" or "NULL". Runs on old Pythons too (3.6+), so that
the FMU's refusal of a Python it cannot run on can be seen from inside that Python.
"""

import ctypes
import sys

binary, uri, guid = sys.argv[1:4]
lib = ctypes.CDLL(binary)
# fmi2CallbackLogger is variadic; the launcher logs ("%s", message), so the message is the sixth argument
Logger = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                          ctypes.c_char_p)
Allocate = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t)
Free = ctypes.CFUNCTYPE(None, ctypes.c_void_p)


class Callbacks(ctypes.Structure):
    _fields_ = [("logger", Logger), ("allocateMemory", Allocate), ("freeMemory", Free),
                ("stepFinished", ctypes.c_void_p), ("componentEnvironment", ctypes.c_void_p)]


def log(env, name, status, category, message, arg):
    text = arg if message == b"%s" and arg else message
    print(f"[{status}] {text.decode(errors='replace')}")


libc = ctypes.CDLL(None)
libc.calloc.restype = ctypes.c_void_p
libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
libc.free.argtypes = [ctypes.c_void_p]
callbacks = Callbacks(Logger(log), Allocate(lambda n, size: libc.calloc(n, size)), Free(lambda p: libc.free(p)),
                      None, None)
lib.fmi2Instantiate.restype = ctypes.c_void_p
lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                ctypes.POINTER(Callbacks), ctypes.c_int, ctypes.c_int]
instance = lib.fmi2Instantiate(b"ctypes", 1, guid.encode(), uri.encode(), ctypes.byref(callbacks), 0, 0)
print("instantiated" if instance else "NULL")
sys.stdout.flush()
