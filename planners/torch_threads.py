"""One torch thread for a block of code: ``with single_threaded(): ...`` (the caller's thread count restored after).

Small forward passes (G-FCNN grading a bundle, a policy's one-observation step) are faster on one thread than handed
to a thread pool on shared CPUs, and parallel workers each take one thread. It lives here, the lowest package that
runs torch, so that both ``planners.fluid.gfcnn`` and ``agents`` use the one definition.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator


@contextlib.contextmanager
def single_threaded() -> Iterator[None]:
    """Run the body with one torch thread, restoring the previous count after."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)
