"""A chunk function that kills its worker process once (importable by Dask workers: ctest puts
tests/python on PYTHONPATH)."""

import os

import bigrasp.batch


def exit_once(marker, *args):
    """os._exit()s on the first call anywhere (the marker file is created atomically), then
    runs the chunk as bigrasp.batch.run_chunk does."""
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return bigrasp.batch.run_chunk(*args)
    os.write(fd, str(os.getpid()).encode())
    os.close(fd)
    os._exit(17)
