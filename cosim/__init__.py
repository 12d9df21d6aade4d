"""Running the quadrotor components: reference runs, results, plots and the ``quadfmu`` command."""
