"""Reading and checking im3hrl result files (docs/results-format.md): the one reader of analysis/.

  load(path, methods) -> (open h5py.File, {method: {"modules", "achievable", "trials"}})
  open_results(path)  -> the file, checked from its superblock and read once in a child first
  pool(methods, path, method, info)   a method's seeds of several files, as one method
  stack_by_seed(trials, dataset)      one series of every seed, cut to the rows all hold
A file that is not a readable result raises ResultFileError ("PATH: what is wrong"); nothing
here prints or exits: the command-line tools turn an InputError into one line on stderr and
exit 2 (analysis/cli.py). Unfinished files (.h5.part) are read in SWMR mode.
"""
import json
import os
import signal
import time

import h5py
import numpy as np


HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


class InputError(Exception):
    """Input an analysis tool cannot use: the tools print the message as one line on stderr and
    exit 2, the im3hrl program's contract."""


class ResultFileError(InputError):
    """A file that is not a readable im3hrl result, or not one these tools can use together with
    the others given; str() is "PATH: what is wrong"."""

    def __init__(self, path, problem):
        super().__init__(f"{path}: {problem}")
        self.path = path
        self.problem = problem


class UsageError(InputError):
    """A command-line value that cannot be used (--out, --method, --level, ...)."""


def check_file(path):
    """What h5py would report with a traceback, or not at all: a truncated file makes HDF5's
    SWMR reader retry for minutes. Checked from the superblock before h5py opens the file."""
    if not os.path.exists(path):
        raise ResultFileError(path, "no such file")
    if os.path.isdir(path):
        raise ResultFileError(path, "is a directory")
    if not os.path.isfile(path):
        raise ResultFileError(path, "not a regular file")
    try:
        with open(path, "rb") as f:
            head = f.read(64)
    except OSError as e:
        raise ResultFileError(path, f"cannot open: {e.strerror}") from None
    size = os.path.getsize(path)
    if len(head) < 8 or head[:8] != HDF5_SIGNATURE:
        raise ResultFileError(
            path, f"not an HDF5 file ({'it is empty' if size == 0 else 'no HDF5 signature'})")
    version = head[8]
    offset_size = head[13] if version <= 1 else head[9]
    base_at = 24 if version == 0 else (28 if version == 1 else 12)
    eof_at = base_at + 2 * offset_size
    if offset_size not in (4, 8) or len(head) < eof_at + offset_size:
        raise ResultFileError(path, "not a readable HDF5 file")
    base = int.from_bytes(head[base_at:base_at + offset_size], "little")
    eof = int.from_bytes(head[eof_at:eof_at + offset_size], "little")
    if base + eof > size:
        raise ResultFileError(path, f"truncated HDF5 file ({size} bytes of the {base + eof} its "
                                    "superblock records)")


def read_everything(path):
    """Opens the file and reads every attribute and dataset (what the figures may touch)."""
    f = open_results_unchecked(path)

    def read(_, obj):  # returns None: anything else would stop visititems
        dict(obj.attrs.items())
        if isinstance(obj, h5py.Dataset):
            obj[()]

    dict(f.attrs.items())
    f.visititems(read)


def probe(path):
    """Reads the whole file once in a forked child: HDF5 1.10 itself can crash on some corrupt
    files (found by fuzzing the C++ reader), and a dataset can fail to read only when the
    figures reach it; either becomes a ResultFileError before anything is drawn."""
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(read_end)
        os.dup2(os.open(os.devnull, os.O_WRONLY), 2)
        code = 0
        try:
            read_everything(path)
        except ResultFileError as e:  # the path is in the parent's message already
            os.write(write_end, e.problem.encode()[:500])
            code = 2
        except BaseException as e:  # noqa: B902 - any failure is reported by the parent
            os.write(write_end, str(e).encode()[:500])
            code = 2
        os._exit(code)
    os.close(write_end)
    # Bounded: some corrupt files keep HDF5 busy for minutes (found by fuzzing the C++ reader).
    deadline = time.monotonic() + 30
    done, status = os.waitpid(pid, os.WNOHANG)
    while done == 0 and time.monotonic() < deadline:
        time.sleep(0.01)
        done, status = os.waitpid(pid, os.WNOHANG)
    if done == 0:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        os.close(read_end)
        raise ResultFileError(path, "malformed result file: reading it did not finish within 30 s")
    with os.fdopen(read_end, "rb") as r:
        message = r.read().decode(errors="replace")
    if os.WIFSIGNALED(status):
        raise ResultFileError(path, "malformed result file: the HDF5 library crashed reading it "
                                    f"(signal {os.WTERMSIG(status)})")
    if os.WEXITSTATUS(status) != 0 and message:
        raise ResultFileError(path, f"malformed result file: {message}")


def open_results(path):
    check_file(path)
    probe(path)
    return open_results_unchecked(path)


def open_results_unchecked(path):
    try:
        return h5py.File(path, "r")
    except OSError:
        pass
    try:
        return h5py.File(path, "r", libver="latest", swmr=True)
    except OSError as e:
        raise ResultFileError(path, f"cannot open as an HDF5 file ({e})") from None


def strings(dataset):
    return [v.decode() if isinstance(v, bytes) else str(v) for v in dataset[()]]


def _series():
    """{dataset: (rank, columns are modules)} of every trial series, from the schema the engine
    prints (`im3hrl schema`; a test keeps result_schema.json equal to it)."""
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "result_schema.json")) as f:
        schema = json.load(f)
    return {s["path"]: (2 if s["per_module"] else 1, s["per_module"])
            for s in schema["trial_series"]}


SERIES = _series()


def check_trial(path, where, trial, modules, finished=False):
    """Ranks, types and module columns of every series; in a finished run (every row whole) also
    equal lengths within each group, which the readers otherwise cut to the shortest."""
    for name, (rank, by_module) in SERIES.items():
        if name not in trial:
            raise ResultFileError(path, f"malformed result file: dataset {where}/{name} is "
                                        "missing")
        d = trial[name]
        if not isinstance(d, h5py.Dataset) or d.ndim != rank or d.dtype.kind not in "iuf" or (
                by_module and d.shape[1] != modules):
            raise ResultFileError(
                path, f"malformed result file: dataset {where}/{name} has shape {d.shape} and "
                      f"type {getattr(d, 'dtype', '?')}, expected rank {rank}"
                      + (f" with {modules} columns" if by_module else ""))
    if finished:
        for group in ("eval", "curriculum"):
            lengths = {n: trial[n].shape[0] for n in SERIES if n.startswith(group + "/")}
            if len(set(lengths.values())) > 1:
                raise ResultFileError(
                    path, f"malformed result file: the {group} series of the finished trial "
                          f"{where} differ in length ({lengths})")


def require_hard_links(path, group, where=""):
    """Refuses anything under `group` that is a soft or external link: the engine writes neither,
    and an external link would make the reader open whatever file a crafted result names."""
    for name in group.keys():
        link = group.get(name, getlink=True)
        if not isinstance(link, h5py.HardLink):
            kind = "link to another file" if isinstance(link, h5py.ExternalLink) else "soft link"
            raise ResultFileError(path, f"{where}{name} is a {kind}; result files hold only plain "
                                        "groups and datasets")
        child = group[name]
        if isinstance(child, h5py.Group):
            require_hard_links(path, child, f"{where}{name}/")


def pool(methods, path, method, info):
    """Adds one file's `info` of `method` to `methods`: a method already there (read from an
    earlier file) gains these seeds; a seed in both, or other modules, is an error."""
    if method not in methods:
        methods[method] = info
        return
    known = methods[method]
    if known["modules"] != info["modules"] or list(known["achievable"]) != list(
            info["achievable"]):
        raise ResultFileError(path, f"method {method} has other modules here ({info['modules']}) "
                                    f"than in an earlier file ({known['modules']})")
    twice = sorted(set(known["trials"]) & set(info["trials"]))
    if twice:
        raise ResultFileError(path, f"{method} seed {twice[0]} is in an earlier file too")
    known["trials"] = dict(sorted({**known["trials"], **info["trials"]}.items()))


def check_header(path, f):
    """The root's format attributes and links, and its trials group."""
    if f.attrs.get("format") != "im3hrl-results":
        raise ResultFileError(path, "not an im3hrl result file (no format=\"im3hrl-results\")")
    if f.attrs.get("format_version") != 1:
        raise ResultFileError(path, f"result format_version {f.attrs.get('format_version')} is "
                                    "not supported (this script reads version 1)")
    require_hard_links(path, f)
    if "trials" not in f:
        raise ResultFileError(path, "malformed result file: no group trials")


def load(path, methods=None):
    """{method: {"modules": [...], "achievable": [...], "trials": {seed: group}}}, added to
    `methods`: a method already there gains this file's seeds (a seed in both, or other modules,
    is an error). Raises ResultFileError for a file that is not a readable im3hrl result."""
    methods = {} if methods is None else methods
    f = open_results(path)
    try:
        check_header(path, f)
        for method, group in f["trials"].items():
            modules = strings(group["modules/name"])
            achievable = list(group["modules/achievable"][()])
            if not modules or len(achievable) != len(modules):
                raise ResultFileError(path, f"malformed result file: trials/{method}/modules")
            trials = {}
            for name, trial in group.items():
                if name.startswith("seed_"):
                    check_trial(path, f"trials/{method}/{name}", trial, len(modules),
                                finished=f.attrs.get("status") == "complete")
                    trials[int(name[5:])] = trial
            pool(methods, path, method,
                 {"modules": modules, "achievable": achievable, "trials": trials})
    except (KeyError, OSError, ValueError, TypeError, AttributeError, IndexError) as e:
        raise ResultFileError(path, f"malformed result file: {e}") from None
    return f, methods


def stack_by_seed(trials, dataset):
    """Rows common to every seed: (seeds, rows, ...) plus the episode axis of that length.
    Rows are appended field by field, so a growing or crashed file may hold one more value in
    some series: everything is cut to the shortest."""
    group = dataset.split("/")[0]
    series, episodes = [], []
    for t in trials.values():
        n = min(t[dataset].shape[0], t[group + "/episode"].shape[0])
        if n > 0:
            series.append(t[dataset][:n])
            episodes.append(t[group + "/episode"][:n])
    if not series:
        return None, None
    n = min(s.shape[0] for s in series)
    return np.stack([s[:n] for s in series]), episodes[0][:n]
