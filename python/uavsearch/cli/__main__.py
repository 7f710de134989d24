"""``python -m uavsearch.cli``: the command line (the same as ``uavsearch``)."""

from . import entry

if __name__ == "__main__":
    entry()
