import sys

from .cli.main import main

if __name__ == "__main__":  # not when a spawned process (a Dask worker) re-imports the main module
    sys.exit(main())
