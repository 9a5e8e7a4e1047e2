"""Everything that knows MuJoCo: worlds, plants, sonar, low-level control, episodes, metrics, CLI."""

import os

# dm_control picks an OpenGL backend when imported and warns when there is no display. The harness
# renders nothing through dm_control (Rerun draws the runs), so it asks for none unless the user did.
os.environ.setdefault("MUJOCO_GL", "disable")

# The thread pools a sweep worker pins to one thread each (harness.evaluate, harness.bench): MuJoCo is
# single-threaded, and BLAS/OpenMP threads only compete with the other workers for the cores.
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
