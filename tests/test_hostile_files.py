"""Hostile and malformed model files (tests/hostile_corpus.py): contained, clear, never a crash.

Every case runs in a subprocess with a 4 GiB address-space limit and a 20 s
watchdog, several cases per interpreter (imports cost about a second); the
interpreter reports each case as it finishes, so when one dies (a crash, or
the watchdog ending a hang) the case it was running is known, and the cases
after it go on in a new interpreter. An audit hook in the subprocess records every file opened or
folder listed outside the case's folder (the interpreter's own files aside)
and every socket; the secret files beside the cases carry a marker that must
not appear in what a case reads, nor in the GLB it is converted to.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

import hostile_corpus
from pvtexmap.fileaccess import ModelFolder, OutsideReferenceWarning
from hostile_corpus import CANARIES, CASES, TIMEOUT

RUNNER = Path(hostile_corpus.__file__)
BATCH = 16  # cases per interpreter
STARTUP = 30  # seconds an interpreter may take to start and import, on top of TIMEOUT


def _run(root, names, timeout):
    """The JSON results a runner prints for ``names`` (as many as it finished), and how it
    ended."""
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    try:
        done = subprocess.run([sys.executable, str(RUNNER), root, *names], capture_output=True,
                              text=True, timeout=timeout, cwd=root, env=env)
        output, code, stderr = done.stdout, done.returncode, done.stderr
    except subprocess.TimeoutExpired as expired:
        output, code = expired.stdout or "", "timeout"
        output = output.decode() if isinstance(output, bytes) else output
        stderr = expired.stderr.decode(errors="replace") if expired.stderr else ""
    results = {}
    for line in output.splitlines():
        result = json.loads(line)
        results[result["name"]] = result
    return results, code, stderr[-2000:]


def _run_batch(root, names):
    """The results of ``names``: when the interpreter dies, the case it was running gets
    the crash or the timeout, and the cases after it run in a new interpreter."""
    results = {}
    while names:
        done, code, stderr = _run(root, names, TIMEOUT * len(names) + STARTUP)
        results.update(done)
        left = [name for name in names if name not in done]
        if code == 0 or not left:
            break
        culprit, names = left[0], left[1:]
        hang = code == "timeout" or "Timeout (" in stderr
        results[culprit] = {
            "name": culprit, "outcome": "hang" if hang else "crash",
            "detail": (f"killed by {signal.Signals(-code).name}; " if isinstance(code, int)
                       and code < 0 else f"exit {code}; ") + f"stderr: {stderr}"}
    return results


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    root = str(tmp_path_factory.mktemp("hostile").resolve())
    hostile_corpus.build(root)
    names = [case.name for case in CASES + CANARIES]
    batches = [names[i:i + BATCH] for i in range(0, len(names), BATCH)]
    results = {}
    with ThreadPoolExecutor(2) as pool:
        for part in pool.map(lambda batch: _run_batch(root, batch), batches):
            results.update(part)
    return root, results


def test_the_corpus_covers_what_it_should():
    names = " ".join(case.name for case in CASES)
    assert len(CASES) >= 150
    for kind in ["dotdot", "absolute", "percent", "proc-environ", "etc-passwd", "symlink",
                 "file-uri", "http", "unc", "drive", "obj-mtllib", "mtl-map", "metaimage",
                 "corrupt-zlib", "ihdr", "no-idat", "short-idat", "huge-png", "huge-jpg",
                 "huge-bmp", "huge-pgm", "index-past-count", "node-cycle", "self-child",
                 "many-usemtl", "nan", "inf", "offset-negative", "vt-zero",
                 "negative-past-start", "cmyk-jpeg", "bad-base64", "json", "glb-truncated",
                 "length", "stride"]:
        assert kind in names, kind


@pytest.mark.parametrize("name", [case.name for case in CANARIES])
def test_the_checks_see_a_trusted_read_of_the_secrets(outcomes, name):
    """allow_outside=True reads the secret files: the audit hook and the marker see it."""
    result = outcomes[1][name]
    assert any(f"{os.sep}secret{os.sep}secret." in opened for opened in result["outside"])
    if name == "canary-mtl-map":  # the secret image's pixels spell the marker
        assert result["outcome"] == "ok" and result["secret_in_result"], result


# Python's own exceptions leaking out of a reader: never the error a file gets
_INTERNAL = {"IndexError", "KeyError", "TypeError", "AttributeError", "RecursionError",
             "LinAlgError", "Error", "error", "UnicodeDecodeError", "OverflowError",
             "ZeroDivisionError", "JSONDecodeError"}


@pytest.mark.parametrize("case", CASES, ids=[case.name for case in CASES])
def test_hostile_file(outcomes, case):
    root, results = outcomes
    result = results[case.name]
    outcome = result["outcome"]
    assert outcome in ("ok", "error"), f"{outcome}: {result.get('detail', '')}"
    assert not result["outside"], f"opened outside the model's folder: {result['outside']}"
    if outcome == "error":
        message = result["message"]
        assert case.expect in ("error", "safe"), f"refused a file that should read: {message}"
        assert result["is_value_error"] and result["type"] not in _INTERNAL, \
            f"{result['type']}: {message}"
        names = {Path(name).name for name in case.files} | {case.model}
        assert any(name in message for name in names), f"the message names no file: {message}"
        if case.element:
            assert re.search(case.element, message, re.IGNORECASE), \
                f"the message does not name {case.element!r}: {message}"
        return
    assert case.expect in ("ok", "safe"), f"read a file that should be refused: {result}"
    assert not result["secret_in_result"], "the secret's bytes are in what was read"
    assert not result.get("secret_in_output"), "the secret's bytes are in the converted GLB"
    assert result["finite"], "the points read are not all finite"
    for key in ("points", "cells"):
        if getattr(case, key) is not None:
            assert result[key] == getattr(case, key), (key, result)
    if case.textures is not None:
        assert result["textures"] == case.textures
    if case.warns:
        assert case.warns in result["warnings"], result["warnings"]


def test_a_missing_file_is_told_from_one_outside(tmp_path):
    """A name that is simply not there warns as missing; one that leads out, as outside."""
    import warnings

    model = tmp_path / "model"
    (model / "sub").mkdir(parents=True)
    (tmp_path / "outside.png").write_bytes(b"x")
    (model / "link.png").symlink_to(tmp_path / "outside.png")
    folder = ModelFolder(model / "m.gltf")
    for reference in ["gone.png", "sub/gone.png", "sub/../gone.png"]:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            assert folder.resolve(reference, what="image 0") is None
        assert [type(w.message) for w in caught] == [UserWarning], reference
        assert f"image 0 {reference!r} does not exist in" in str(caught[0].message)
    for reference in ["../outside.png", "link.png", "sub", "/etc/passwd", "http://x/gone.png",
                      "C:\\gone.png", "../model/../../outside.png"]:
        with pytest.warns(OutsideReferenceWarning, match="it is not opened"):
            assert folder.resolve(reference, what="image 0") is None
