"""The FMI 2.0 platform names of this machine."""

from __future__ import annotations


def platform_folder() -> tuple[str, str]:
    """FMI 2.0's binaries/ folder and library suffix for this machine."""
    import platform
    import sys

    bits = "64" if platform.machine().endswith("64") else "32"
    if sys.platform.startswith("win"):
        return f"win{bits}", ".dll"
    if sys.platform == "darwin":
        return f"darwin{bits}", ".dylib"
    return f"linux{bits}", ".so"
