"""What the command-line tools of analysis/ share: the output folder's checks and the exit code.

  run(main)              calls main(); an InputError (results.ResultFileError, UsageError)
                         becomes "TOOL: message" on stderr and exit 2 (the im3hrl program's
                         contract for bad input)
  check_out_folder(out)  --out must be creatable and writable (nothing created yet)
  make_out_folder(out)   creates it, once every input has been read
"""
import os
import sys

from analysis.results import InputError, UsageError


def run(main):
    try:
        main()
    except InputError as e:
        print(f"{os.path.basename(sys.argv[0])}: {e}", file=sys.stderr)
        sys.exit(2)


def check_out_folder(out):
    """The output folder must be creatable and writable; nothing is created here."""
    if os.path.exists(out) and not os.path.isdir(out):
        raise UsageError(f"--out {out}: exists and is not a folder")
    parent = out
    while not os.path.exists(parent):
        parent = os.path.dirname(parent) or "."
    if not os.path.isdir(parent) or not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"--out {out}: cannot write in {parent}")


def make_out_folder(out):
    """Called only once every input has been read: a bad file leaves no empty folder behind."""
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        raise UsageError(f"--out {out}: {e.strerror}") from None
