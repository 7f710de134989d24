"""A child process under a file-size limit, as on a full disk (the output tests)."""

import os
import resource
import signal


def file_size_limit(nbytes: int) -> dict:
    """Keywords of ``subprocess.run`` for a child that can write no file past
    ``nbytes`` bytes (a write past it fails with EFBIG, as on a full disk).

    The child writes no bytecode cache: CPython writes a ``.pyc`` with one
    write whose count it does not check (``importlib``'s ``_write_atomic``),
    so under the limit it renames a truncated file into ``__pycache__``, and
    every later import of that module fails (EOFError) in every process that
    shares the venv. Seen here: four ``.pyc`` files of exactly 20,000 bytes
    after ``test_a_full_disk_leaves_no_half_written_output`` ran with the
    cache on, and the test's second round then failing at import."""

    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, nbytes))

    return {"preexec_fn": limit, "env": dict(os.environ, PYTHONDONTWRITEBYTECODE="1")}
