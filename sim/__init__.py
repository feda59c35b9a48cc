"""arcloc simulator side: scenarios, SUMO, ground truth, sensors, the closed loop, metrics, CLI.

Data flows one way: scenario files -> net build + lane map -> libsumo drive -> truth -> CAN/GPS
synthesis -> the online localizer (package ``localizer``) -> metrics -> result files.
"""

import os

# One simulation per process, numpy on short arrays: OpenBLAS's worker threads only spin
# beside the loop (measured with callgrind: ~2,500 instructions per step on a second core).
# Set before numpy is imported; an explicit setting in the environment wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
