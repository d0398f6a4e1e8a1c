"""help(lsps) documents every function: each public name, and each public method and property of
each class, has a docstring of its own (not only pybind11's signature line)."""

import inspect
import re

import lsps


def own_doc(obj):
    doc = (inspect.getdoc(obj) or "").strip()
    lines = doc.splitlines()
    # pybind11 writes the signature "name(arg: type) -> type" first: a docstring needs more than that.
    if lines and re.match(r"^\w+\(.*\)( -> .*)?$", lines[0]):
        lines = lines[1:]
    return any(line.strip() for line in lines)


def test_every_public_name_documented():
    missing = []
    for name in lsps.__all__:
        obj = getattr(lsps, name)
        if isinstance(obj, str):
            continue
        if not own_doc(obj):
            missing.append(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for attr, member in vars(obj).items():
                if attr.startswith("_") or attr in ("mro",):
                    continue
                if isinstance(member, property) or callable(member) or hasattr(member, "__get__"):
                    if not own_doc(member):
                        missing.append(name + "." + attr)
    assert not missing, "undocumented: " + ", ".join(missing)


def test_help_renders():
    text = inspect.getdoc(lsps)
    assert "Learner" in text and "read_rollout_log" in text
