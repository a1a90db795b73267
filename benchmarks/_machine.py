"""Machine description printed by every benchmark."""

import os
import platform

import numpy as np


def describe():
    """One line: CPU, cores, Python, numpy."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = "load average %.2f %.2f %.2f (1, 5, 15 min)" % os.getloadavg()
    except OSError:
        load = "load average unknown"
    return (f"machine: {cpu}; {os.cpu_count()} cores; Python {platform.python_version()}; "
            f"numpy {np.__version__}; {platform.system()} {platform.release()}; {load}")
