"""Whether this process is one rank of an MPI run, and which one.

A run is parallel when an MPI launcher started it (``mpiexec -n N pcslab ...``): MPICH's Hydra
sets ``PMI_SIZE``, Open MPI ``OMPI_COMM_WORLD_SIZE``, MVAPICH ``MV2_COMM_WORLD_SIZE``. Only then
is mpi4py imported (importing it starts MPI), so a serial run never needs it. Rank 0 is the one
that writes results and speaks; the others compute their share and stay silent.
"""

from __future__ import annotations

import functools
import os

from pcslab.errors import InputError

#: environment variables in which MPI launchers give the number of ranks
SIZE_VARIABLES = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "MV2_COMM_WORLD_SIZE")

INSTALL_HINT = (
    "run `make mpi`, or install MPICH and OpenBLAS (apt-get install mpich libmpich-dev "
    'libopenblas-dev) and then pip install -e ".[mpi]"'
)


def launched_size() -> int:
    """The number of ranks the launcher started (1 when not started by one)."""
    for name in SIZE_VARIABLES:
        value = os.environ.get(name, "")
        if value.isdigit():
            return int(value)
    return 1


@functools.cache
def comm():
    """mpi4py's ``COMM_WORLD`` in a parallel run, else None."""
    if launched_size() <= 1:
        return None
    try:
        from mpi4py import MPI
    except ImportError as e:
        raise InputError(
            f"started by mpiexec with {launched_size()} ranks, but mpi4py cannot be imported ({e}); {INSTALL_HINT}"
        ) from None
    return MPI.COMM_WORLD


def size() -> int:
    c = comm()
    return 1 if c is None else c.Get_size()


def rank() -> int:
    c = comm()
    return 0 if c is None else c.Get_rank()


def is_root() -> bool:
    """This process writes the results: the only one of a serial run, rank 0 of a parallel one."""
    return rank() == 0


def share(value):
    """Rank 0's ``value`` on every rank (itself in a serial run)."""
    c = comm()
    return value if c is None else c.bcast(value, root=0)
