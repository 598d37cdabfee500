"""Child process of `cosim.fmi.build`:
`python -m cosim.fmi._build_worker OUT SRC HELPERS [SRC HELPERS]`.

HELPERS is an os.pathsep-separated list of package folders that travel as project files.
"""

import os
import sys


def main(argv: list[str]) -> int:
    from pythonfmu.builder import FmuBuilder

    out, rest = argv[0], argv[1:]
    for src, helpers in zip(rest[0::2], rest[1::2]):
        files = [h for h in helpers.split(os.pathsep) if h]
        for h in files:  # pythonfmu imports the script before it copies the project files
            parent = os.path.dirname(os.path.abspath(h))
            if parent not in sys.path:
                sys.path.insert(0, parent)
        FmuBuilder.build_FMU(src, dest=out, project_files=files)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
