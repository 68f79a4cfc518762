import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fpcell
from fpcell.core.errors import ArtefactError
from fpcell.io.envelope import Envelope, dump_envelope, expect, load_envelope

DIGEST = "sha256:" + "ab" * 32

plain = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False, allow_infinity=False) | st.text(),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=12,
)


def make(kind="path", schema=(2, 1), **changes):
    fields = dict(inputs={"cell": DIGEST}, config={"step": 0.01}, summary={"points": 3})
    fields.update(changes)
    return Envelope.new(kind, schema, **fields)


def one_line_error(fn, *args) -> str:
    with pytest.raises(ArtefactError) as info:
        fn(*args)
    message = str(info.value)
    assert "\n" not in message
    return message


def test_new_fills_producer_from_package_version():
    assert make().producer == f"fpcell {fpcell.__version__}"


@settings(max_examples=60, deadline=None)
@given(config=st.dictionaries(st.text(max_size=8), plain), summary=st.dictionaries(st.text(), plain))
def test_dict_and_json_round_trip(config, summary):
    env = make(config=config, summary=summary)
    assert Envelope.from_dict(env.to_dict()) == env
    assert Envelope.from_dict(json.loads(dump_envelope(env))) == env


def test_to_dict_layout_and_canonical_json():
    env = make()
    assert env.to_dict() == {
        "kind": "path",
        "schema": "2.1",
        "producer": f"fpcell {fpcell.__version__}",
        "inputs": {"cell": DIGEST},
        "config": {"step": 0.01},
        "summary": {"points": 3},
    }
    assert dump_envelope(env) == (
        '{"config":{"step":0.01},"inputs":{"cell":"%s"},"kind":"path",'
        '"producer":"fpcell %s","schema":"2.1","summary":{"points":3}}' % (DIGEST, fpcell.__version__)
    )


def test_config_is_copied_as_plain_data():
    config = {"limits": (1, 2.5), "nested": {"xs": [np.float64(0.5)]}}
    env = make(config=config)
    config["limits"] = None
    assert env.config == {"limits": [1, 2.5], "nested": {"xs": [0.5]}}
    assert type(env.config["nested"]["xs"][0]) is float


@pytest.mark.parametrize(
    "changes",
    [
        {"kind": ""},
        {"kind": "Path"},
        {"kind": 3},
        {"schema": (1,)},
        {"schema": (1, -1)},
        {"schema": (True, 0)},
        {"schema": [1, 0]},
        {"schema": (1.0, 0)},
        {"producer": ""},
        {"inputs": {"cell": "md5:abc"}},
        {"inputs": {"cell": "sha256:" + "AB" * 32}},
        {"inputs": {"": DIGEST}},
        {"inputs": []},
        {"config": {"n": np.int64(3)}},
        {"config": {"x": float("nan")}},
        {"config": {1: "a"}},
        {"config": {"s": {1, 2}}},
        {"summary": [1, 2]},
    ],
)
def test_invalid_fields_are_refused(changes):
    fields = dict(
        kind="path", schema=(1, 0), producer="fpcell 0.1.0", inputs={}, config={}, summary={}
    )
    fields.update(changes)
    with pytest.raises(ValueError):
        Envelope(**fields)


@pytest.mark.parametrize(
    "mutate",
    [
        lambda d: d.pop("summary"),
        lambda d: d.update(extra=1),
        lambda d: d.update(schema="2"),
        lambda d: d.update(schema="2.x"),
        lambda d: d.update(schema=[2, 1]),
    ],
)
def test_from_dict_refuses_missing_unknown_or_malformed_fields(mutate):
    data = make().to_dict()
    mutate(data)
    with pytest.raises(ValueError):
        Envelope.from_dict(data)


def test_from_dict_refuses_non_object():
    with pytest.raises(ValueError):
        Envelope.from_dict([1, 2])


@pytest.mark.parametrize("schema", [(2, 0), (2, 1), (2, 7)])
def test_expect_accepts_same_major_any_minor(schema):
    expect(make(schema=schema), "path", 2, "a.npz")


def test_expect_refuses_other_kind():
    message = one_line_error(expect, make(kind="graph"), "path", 2, "part/graph.npz")
    assert message == "part/graph.npz: is a 'graph' artefact, expected 'path'"


def test_expect_refuses_newer_major():
    message = one_line_error(expect, make(schema=(3, 0)), "path", 2, "p.npz")
    assert message == "p.npz: schema 3.0 is newer than this fpcell reads (2.x); upgrade fpcell"


def test_expect_refuses_older_major():
    message = one_line_error(expect, make(schema=(1, 4)), "path", 2, "p.npz")
    assert message.startswith("p.npz: schema 1.4 is older than this fpcell reads (2.x)")


def test_load_envelope_round_trip():
    env = make()
    assert load_envelope(dump_envelope(env).encode(), "path", 2, "p.npz") == env


@pytest.mark.parametrize("text", [b"", b"{", b"\xff\xfe", b"[]", b'{"kind": "path"}', b"null"])
def test_load_envelope_refuses_bad_text(text):
    assert one_line_error(load_envelope, text, "path", 2, "p.npz").startswith("p.npz: ")


def test_load_envelope_reports_newer_major_before_layout_problems():
    future = {"kind": "path", "schema": "3.0", "layout": "changed"}
    message = one_line_error(load_envelope, json.dumps(future), "path", 2, "p.npz")
    assert "newer than this fpcell reads" in message


def test_load_envelope_reports_other_kind():
    text = dump_envelope(make(kind="graph"))
    assert "is a 'graph' artefact, expected 'path'" in one_line_error(load_envelope, text, "path", 2, "g.npz")
