"""``python -m uavsearch``: the command line (the same as ``uavsearch``)."""

from .cli import entry

if __name__ == "__main__":
    entry()
