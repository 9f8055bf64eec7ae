"""Imported once by the local backend's forkserver (:data:`server.campaign.backends.PRELOAD`):
imports the twin, keeps BLAS to one thread and loads the compiled kernels
(:func:`~server.campaign.worker.load_kernels`), so every worker forked from the forkserver
starts its first flight at once instead of after ~0.5 s of numba cache loading.

The forkserver's preload can only import modules by name, hence work done at import time
here; nothing else imports this module. A failed kernel load is not fatal (the forkserver
ignores only ImportError in a preload and would otherwise die): the workers then load the
kernels on their first flight, as before.
"""

from server.campaign.worker import load_kernels, warm_up

warm_up()
try:
    load_kernels()
except Exception:  # an optimisation only: the campaign's own flights report errors
    pass
