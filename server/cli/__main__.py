"""``python -m server.cli``: the ``twin`` command line."""

from server.cli import main

if __name__ == "__main__":  # not when a forkserver or spawned worker imports __main__
    raise SystemExit(main())
