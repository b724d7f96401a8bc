"""Whether result files are runs of one study: their effective specs agree apart from the
experiment's name, seeds and methods (each method's table carries the env and schedule it ran
with, and the first method's are compared), and a method's table is the same in every file that
holds it. Used by compare_methods.py and figures.py --join.

  check_specs(paths, specs, any_spec) -> notes; ResultFileError on a difference unless any_spec
  spec_of(path, h5file) -> the file's effective spec as a dict (ResultFileError if not TOML)
  pick_methods(requested, known) -> UsageError naming a --method that no file holds
  keep_tables(spec, names)       -> the spec with only these methods' tables
  swept_key(specs, names)        -> (key, {method: value}) when the methods' tables differ in one
                                    numeric key only (a parameter sweep), else None
"""
import tomllib

from analysis.results import ResultFileError, UsageError


def flatten(table, prefix=""):
    """{dotted key: value} of a TOML table (arrays of tables stay values)."""
    items = {}
    for key, value in table.items():
        if isinstance(value, dict):
            items.update(flatten(value, f"{prefix}{key}."))
        else:
            items[f"{prefix}{key}"] = value
    return items


def differences(a, b):
    """Dotted keys whose values differ between two flattened tables, sorted."""
    return sorted(k for k in set(a) | set(b) if a.get(k, "<absent>") != b.get(k, "<absent>"))


def spec_of(path, f):
    try:
        return tomllib.loads(str(f.attrs.get("spec", "")))
    except tomllib.TOMLDecodeError as e:
        raise ResultFileError(path, f"malformed result file: its spec attribute is not TOML "
                                    f"({e})") from None


def pick_methods(requested, known):
    unknown = [m for m in requested if m not in known]
    if unknown:
        raise UsageError(f"--method {unknown[0]}: not in the files (methods: {', '.join(known)})")


def keep_tables(spec, names):
    spec["method"] = [t for t in spec.get("method", []) if t.get("name") in names]
    return spec


def check_specs(paths, specs, any_spec):
    """ResultFileError unless the runs agree apart from the experiment's name, seeds and methods,
    and each method's table is the same in every file that holds it (under any_spec the
    differences become notes); returns notes for summary.md."""
    notes, tables, first_rest, first_path = [], {}, None, None
    for path, spec in zip(paths, specs):
        if not spec.get("method"):  # none of the compared methods is in this file
            continue
        rest = {k: v for k, v in spec.items() if k != "method"}
        rest["experiment"] = {k: v for k, v in rest.get("experiment", {}).items()
                              if k not in ("name", "seeds", "description")}
        # The protocol: each method's table carries the env and schedule it ran with.
        first = spec["method"][0]
        rest["protocol"] = {k: first[k] for k in ("env", "schedule") if k in first}
        rest = flatten(rest)
        if first_rest is None:
            first_rest, first_path = rest, path
        elif keys := differences(first_rest, rest):
            problem = f"its spec differs from {first_path}'s in {', '.join(keys[:5])}"
            if not any_spec:
                raise ResultFileError(path, problem + " (not one study; --any-spec compares "
                                                      "them anyway)")
            notes.append(f"{path}: {problem}")
        for method in spec["method"]:
            name, table = method.get("name"), flatten(method)
            if name in tables and (keys := differences(tables[name][1], table)):
                keys = ", ".join(keys[:5])
                problem = f"method {name} differs from {tables[name][0]}'s in {keys}"
                if not any_spec:
                    raise ResultFileError(path, problem + " (--any-spec compares them anyway)")
                notes.append(f"{path}: {problem}")
            tables.setdefault(name, (path, table))
    names = list(tables)
    for name in names[1:]:
        keys = [k for k in differences(tables[names[0]][1], tables[name][1]) if k != "name"]
        shown = ", ".join(f"{k} = {tables[name][1].get(k, '<absent>')!r} "
                          f"(vs {tables[names[0]][1].get(k, '<absent>')!r})" for k in keys[:6])
        notes.append(f"{name} differs from {names[0]} in "
                     + (shown + (" ..." if len(keys) > 6 else "") if keys else "nothing"))
    return notes


def swept_key(specs, names):
    """The one key in which the methods' tables differ, with each method's value, when there is
    exactly one, every method has a table and a value of its own, and the values are numbers:
    the methods are one parameter's sweep. A method's table is taken from the first spec holding
    it (check_specs has made them agree; not to be called after --any-spec)."""
    tables = {}
    for spec in specs:
        for method in spec.get("method", []):
            if method.get("name") in names:
                tables.setdefault(method["name"], flatten(method))
    if len(tables) < 2 or set(tables) != set(names):  # a file without a spec: no sweep
        return None
    keys = set()
    first = tables[names[0]]
    for table in tables.values():
        keys.update(k for k in differences(first, table) if k != "name")
    if len(keys) != 1:
        return None
    [key] = keys
    values = {name: table.get(key) for name, table in tables.items()}
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values.values()):
        return None
    if len(set(values.values())) != len(values):  # two methods at one value: not one sweep
        return None
    return key, values
