"""Message logs: constructor checks, exact round trips (landmarks included), every
corruption or old version a clear error, byte-identical files for identical logs, and the
thesis-size file budget."""

from __future__ import annotations

import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from advcomm.messages import MARKER, MessageLog, MessageLogError, read_log, write_log
from advcomm.messages.log_file import ENTRIES, LANDMARK_ENTRY

COMMS_RANGE = 0.35
ROLES = ("cooperative", "cooperative", "cooperative", "malicious")
METADATA = {
    "scenario": "discovery",
    "policy": "data/discovery/adv/malicious/policy.pt",
    "seed": 7,
    "params_hash": "3f2a9c",
    "agent_type": "malicious",
    "comms_range": COMMS_RANGE,
    "extra": {"note": "free fields are kept", "ks": [3, 6]},
}


def make_arrays(episodes=3, steps=5, agents=4, message_dim=3, seed=0) -> dict[str, np.ndarray]:
    """Realistic arrays: smooth random-walk messages and positions, range-based graph."""
    rng = np.random.default_rng(seed)
    shape = (episodes, steps, agents)
    messages = np.cumsum(rng.normal(0.0, 0.05, (*shape, message_dim)), axis=1)
    positions = rng.uniform(-1, 1, (episodes, 1, agents, 2)) + np.cumsum(
        rng.normal(0.0, 0.02, (*shape, 2)), axis=1
    )
    distance = np.linalg.norm(positions[..., :, None, :] - positions[..., None, :, :], axis=-1)
    adjacency = (distance < COMMS_RANGE) & ~np.eye(agents, dtype=bool)
    task = rng.normal(0.0, 1.0, shape)
    return {
        "messages": messages.astype(np.float32),
        "positions": positions.astype(np.float32),
        "adjacency": adjacency,
        "task_rewards": task.astype(np.float32),
        "train_rewards": (task - task.sum(axis=-1, keepdims=True)).astype(np.float32),
    }


def make_landmarks(episodes=3, steps=5, seed=0, **counts) -> dict[str, np.ndarray]:
    """Landmarks as a scenario records them: still targets, projectiles that move."""
    rng = np.random.default_rng(seed)
    counts = counts or {"vip_target": 2, "projectile": 3}
    out = {}
    for kind, n in counts.items():
        start = rng.uniform(-1, 1, (episodes, 1, n, 2))
        step = 0.0 if kind.endswith("target") else 0.02
        walk = np.cumsum(rng.normal(0.0, step, (episodes, steps, n, 2)), axis=1)
        out[kind] = (start + walk).astype(np.float32)
    return out


def make_log(roles=ROLES, metadata=None, landmarks=None, **overrides) -> MessageLog:
    arrays = make_arrays(agents=len(roles))
    arrays.update(overrides)
    return MessageLog(
        roles=roles,
        metadata=METADATA if metadata is None else metadata,
        landmarks=make_landmarks() if landmarks is None else landmarks,
        **arrays,
    )


def filtered_log() -> MessageLog:
    """A log where agent 3 is suppressed on some steps (its outgoing edges removed)."""
    arrays = make_arrays()
    filtered = np.zeros(arrays["adjacency"].shape[:-1], dtype=bool)
    filtered[:, ::2, 3] = True
    arrays["adjacency"] = arrays["adjacency"] & ~filtered[..., None, :]
    return MessageLog(
        roles=ROLES, metadata=METADATA, filtered=filtered, landmarks=make_landmarks(), **arrays
    )


def rewrite_npz(source: Path, target: Path, drop=(), **replace) -> None:
    """Rewrite a log file with plain numpy, dropping or replacing entries."""
    with np.load(source, allow_pickle=False) as archive:
        entries = {name: archive[name] for name in archive.files if name not in drop}
    entries.update(replace)
    np.savez_compressed(target, **entries)


def raises_log_error(match: str):
    return pytest.raises(MessageLogError, match=match)


def one_line(err: pytest.ExceptionInfo) -> str:
    text = str(err.value)
    assert "\n" not in text
    return text


# --- the constructor -------------------------------------------------------------------


def test_properties_roles_and_default_filter():
    log = make_log()
    assert (log.n_episodes, log.n_steps, log.n_agents, log.message_dim) == (3, 5, 4, 3)
    assert log.roles == ROLES
    assert log.agents_with_role("cooperative") == [0, 1, 2]
    assert log.agents_with_role("malicious") == [3]
    assert log.agents_with_role("vip") == []
    assert log.filtered.dtype == np.bool_
    assert log.filtered.shape == (3, 5, 4)
    assert not log.filtered.any()
    assert list(log.landmarks) == ["projectile", "vip_target"]  # sorted by kind
    assert log.landmarks["projectile"].shape == (3, 5, 3, 2)


def test_landmarks_default_to_none_recorded():
    log = MessageLog(roles=ROLES, metadata=METADATA, **make_arrays())
    assert dict(log.landmarks) == {}


def test_roles_accept_a_list_or_array_and_are_stored_as_a_tuple():
    assert make_log(roles=list(ROLES)).roles == ROLES
    assert make_log(roles=np.array(ROLES)).roles == ROLES


def test_arrays_are_read_only_views_and_the_callers_stay_writable():
    arrays = make_arrays(agents=len(ROLES))
    log = MessageLog(roles=ROLES, metadata=METADATA, **arrays)
    with pytest.raises(ValueError, match="read-only"):
        log.messages[0, 0, 0, 0] = 1.0
    arrays["messages"][0, 0, 0, 0] = 1.0  # the caller's array is not frozen
    landmarks = make_landmarks()
    log = make_log(landmarks=landmarks)
    with pytest.raises(ValueError, match="read-only"):
        log.landmarks["projectile"][0, 0, 0, 0] = 1.0
    with pytest.raises(TypeError):
        log.landmarks["wall"] = landmarks["projectile"]  # type: ignore[index]
    landmarks["projectile"][0, 0, 0, 0] = 1.0


def test_metadata_is_kept_as_its_json_round_trip():
    log = make_log(metadata={**METADATA, "ks": (3, 6)})
    assert log.metadata["ks"] == [3, 6]
    assert log.metadata["extra"] == METADATA["extra"]


def test_equality_compares_every_field():
    assert make_log() == make_log()
    assert make_log() != filtered_log()
    assert make_log() != make_log(metadata={**METADATA, "seed": 8})
    other = make_arrays(seed=1)
    assert make_log() != make_log(messages=other["messages"])
    assert make_log() != make_log(landmarks=make_landmarks(seed=1))
    assert make_log() != make_log(landmarks=make_landmarks(projectile=3))
    assert make_log() != make_log(landmarks={})


@pytest.mark.parametrize(
    ("field", "shape", "expected"),
    [
        ("positions", (3, 5, 4, 3), "[episodes, steps, agents, 2] = (3, 5, 4, 2)"),
        ("adjacency", (3, 5, 4, 3), "[episodes, steps, agents, agents] = (3, 5, 4, 4)"),
        ("task_rewards", (3, 4, 4), "[episodes, steps, agents] = (3, 5, 4)"),
        ("train_rewards", (2, 5, 4), "[episodes, steps, agents] = (3, 5, 4)"),
        ("filtered", (3, 5, 5), "[episodes, steps, agents] = (3, 5, 4)"),
    ],
)
def test_wrong_shape_names_field_and_expected_vs_actual(field, shape, expected):
    dtype = np.bool_ if field in ("adjacency", "filtered") else np.float32
    with raises_log_error(field) as err:
        make_log(**{field: np.zeros(shape, dtype=dtype)})
    text = one_line(err)
    assert text.startswith(f"{field}: ")
    assert expected in text
    assert str(shape) in text


def test_messages_must_be_4d_and_agents_must_match_roles():
    with raises_log_error(r"messages: expected a 4-d array .* got shape \(3, 5, 4\)"):
        make_log(messages=np.zeros((3, 5, 4), dtype=np.float32))
    with raises_log_error(
        r"messages: expected shape .*\(3, 5, 5, 3\), got \(3, 5, 4, 3\) \(agents = len\(roles\)\)"
    ):
        MessageLog(roles=(*ROLES, "cooperative"), metadata=METADATA, **make_arrays(agents=4))
    with raises_log_error("messages: steps must be at least 1"):
        make_log(messages=np.zeros((3, 0, 4, 3), dtype=np.float32))


@pytest.mark.parametrize(
    ("field", "dtype"),
    [
        ("messages", np.float64),
        ("positions", np.float16),
        ("adjacency", np.int8),
        ("task_rewards", np.float64),
        ("train_rewards", np.int32),
        ("filtered", np.uint8),
    ],
)
def test_wrong_dtype_names_field_and_both_dtypes(field, dtype):
    value = make_arrays().get(field, np.zeros((3, 5, 4), dtype=bool)).astype(dtype)
    with raises_log_error(f"{field}: expected dtype") as err:
        make_log(**{field: value})
    assert np.dtype(dtype).name in one_line(err)


@pytest.mark.parametrize(
    ("landmarks", "match"),
    [
        ([np.zeros((3, 5, 1, 2), np.float32)], r"landmarks: expected a mapping name -> array"),
        ({"": np.zeros((3, 5, 1, 2), np.float32)}, r"landmarks: name '' must be a non-empty"),
        ({"a/b": np.zeros((3, 5, 1, 2), np.float32)}, r"landmarks: name 'a/b' must be"),
        ({3: np.zeros((3, 5, 1, 2), np.float32)}, r"landmarks: name 3 must be"),
        ({"target": [[0.0, 0.0]]}, r"landmarks\['target'\]: expected a numpy array"),
        (
            {"target": np.zeros((3, 5, 2), np.float32)},
            r"landmarks\['target'\]: expected shape \[episodes, steps, n, 2\] = "
            r"\(3, 5, n, 2\), got \(3, 5, 2\)",
        ),
        ({"target": np.zeros((3, 4, 1, 2), np.float32)}, r"got \(3, 4, 1, 2\)"),
        ({"target": np.zeros((3, 5, 1, 3), np.float32)}, r"got \(3, 5, 1, 3\)"),
        (
            {"target": np.zeros((3, 5, 1, 2))},
            r"landmarks\['target'\]: expected dtype float32, got float64",
        ),
        (
            {"target": np.full((3, 5, 1, 2), np.inf, np.float32)},
            r"landmarks\['target'\]: 30 non-finite values \(first at index \(0, 0, 0, 0\)\)",
        ),
    ],
)
def test_bad_landmarks_are_refused(landmarks, match):
    with raises_log_error(match) as err:
        make_log(landmarks=landmarks)
    one_line(err)


@pytest.mark.parametrize(
    ("events", "match"),
    [
        ({"": np.zeros((3, 4), np.float32)}, r"events: name '' must be a non-empty"),
        (
            {"vip_hits": np.zeros((3, 5), np.float32)},
            r"events\['vip_hits'\]: expected shape \[episodes, agents\] = \(3, 4\), got \(3, 5\)",
        ),
        ({"vip_hits": np.zeros((3, 4))}, r"events\['vip_hits'\]: expected dtype float32"),
    ],
)
def test_bad_events_are_refused(events, match):
    with raises_log_error(match) as err:
        make_log(events=events)
    one_line(err)


def test_event_counters_round_trip_through_the_file(tmp_path):
    events = {"vip_hits": np.arange(12, dtype=np.float32).reshape(3, 4)}
    log = make_log(events=events)
    write_log(tmp_path / "log.npz", log)
    back = read_log(tmp_path / "log.npz")
    assert back == log
    np.testing.assert_array_equal(back.events["vip_hits"], events["vip_hits"])
    assert make_log() != log  # a log without counters is another log


def test_non_arrays_are_refused():
    with raises_log_error("task_rewards: expected a numpy array"):
        make_log(task_rewards=[[0.0]])


def test_non_finite_values_are_refused():
    messages = make_arrays()["messages"].copy()
    messages[1, 2, 3, 0] = np.nan
    with raises_log_error(r"messages: 1 non-finite values \(first at index \(1, 2, 3, 0\)\)"):
        make_log(messages=messages)


def test_self_loops_and_delivered_filtered_senders_are_refused():
    adjacency = make_arrays()["adjacency"].copy()
    adjacency[0, 1, 2, 2] = True
    with raises_log_error("adjacency: agent 2 hears itself at episode 0, step 1"):
        make_log(adjacency=adjacency)

    adjacency = np.zeros((3, 5, 4, 4), dtype=bool)
    adjacency[2, 4, 0, 3] = True  # agent 0 hears agent 3 ...
    filtered = np.zeros((3, 5, 4), dtype=bool)
    filtered[2, 4, 3] = True  # ... although agent 3 is suppressed
    with raises_log_error("adjacency: agent 3 is filtered at episode 2, step 4"):
        make_log(adjacency=adjacency, filtered=filtered)


@pytest.mark.parametrize(
    ("roles", "match"),
    [
        ("cooperative", "roles: expected a sequence"),
        ((), "roles: expected at least one agent"),
        (("cooperative", "", "a", "b"), "roles: entry 1 must be a non-empty string"),
        (("cooperative", 3, "a", "b"), "roles: entry 1 must be a non-empty string"),
    ],
)
def test_bad_roles_are_refused(roles, match):
    with raises_log_error(match):
        make_log(roles=roles)


@pytest.mark.parametrize(
    ("metadata", "match"),
    [
        ({k: v for k, v in METADATA.items() if k != "params_hash"}, r"missing .*params_hash"),
        ({**METADATA, "seed": "7"}, "metadata: seed must be int, got str"),
        ({**METADATA, "seed": True}, "metadata: seed must be int, got bool"),
        ({**METADATA, "curve": np.zeros(2)}, "metadata: not JSON-serialisable"),
        ({**METADATA, "threshold": float("nan")}, "metadata: not JSON-serialisable"),
        (["scenario"], "metadata: expected a dict"),
    ],
)
def test_bad_metadata_is_refused(metadata, match):
    with raises_log_error(match):
        make_log(metadata=metadata)


# --- files -----------------------------------------------------------------------------


@pytest.mark.parametrize("build", [make_log, filtered_log])
def test_round_trip_is_exact(tmp_path, build):
    log = build()
    path = tmp_path / "nested" / "malicious.npz"
    write_log(path, log)
    back = read_log(path)
    assert back == log
    for name in ("messages", "positions", "adjacency", "task_rewards", "train_rewards"):
        assert getattr(back, name).dtype == getattr(log, name).dtype
        np.testing.assert_array_equal(getattr(back, name), getattr(log, name))
    np.testing.assert_array_equal(back.filtered, log.filtered)
    assert back.roles == log.roles
    assert back.metadata == log.metadata
    assert [p.name for p in path.parent.iterdir()] == ["malicious.npz"]  # no temp file left


def test_landmarks_round_trip_whatever_their_kinds(tmp_path):
    path = tmp_path / "log.npz"
    for landmarks in ({}, make_landmarks(target=10), make_landmarks(wall=1, projectile=0)):
        log = make_log(landmarks=landmarks)
        write_log(path, log)
        back = read_log(path)
        assert back == log
        assert list(back.landmarks) == sorted(landmarks)
        for kind, positions in landmarks.items():
            np.testing.assert_array_equal(back.landmarks[kind], positions)
            assert back.landmarks[kind].dtype == np.float32


def test_file_is_a_plain_npz_with_a_marker_and_json_metadata(tmp_path):
    path = tmp_path / "log.npz"
    log = make_log()
    write_log(path, log)
    with np.load(path, allow_pickle=False) as archive:
        kinds = [f"{LANDMARK_ENTRY}projectile", f"{LANDMARK_ENTRY}vip_target"]
        assert archive.files == [*ENTRIES, *kinds]
        np.testing.assert_array_equal(archive["landmarks/projectile"], log.landmarks["projectile"])
        assert str(archive["format"]) == MARKER == "advcomm-message-log/3"
        assert archive["roles"].dtype.kind == "U"
        assert '"agent_type":"malicious"' in str(archive["metadata"])
    with zipfile.ZipFile(path) as archive:
        assert {info.compress_type for info in archive.infolist()} == {zipfile.ZIP_DEFLATED}


def test_overwrite_replaces_and_a_failed_write_keeps_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "log.npz"
    write_log(path, make_log())
    write_log(path, filtered_log())
    assert read_log(path) == filtered_log()

    def explode(*args, **kwargs):
        raise RuntimeError("killed mid-write")

    monkeypatch.setattr(np.lib.format, "write_array", explode)
    with pytest.raises(RuntimeError, match="killed mid-write"):
        write_log(path, make_log())
    monkeypatch.undo()
    assert read_log(path) == filtered_log()
    assert [p.name for p in tmp_path.iterdir()] == ["log.npz"]


def test_identical_logs_give_byte_identical_files(tmp_path, monkeypatch):
    first, second = tmp_path / "a.npz", tmp_path / "b.npz"
    write_log(first, make_log())
    # Another time of day, equal (not identical) arrays, metadata keys in another order:
    # np.savez_compressed would stamp the entries with the clock; this writer must not.
    monkeypatch.setattr(time, "time", lambda: 1.9e9)
    reordered = dict(reversed(list(METADATA.items())))
    arrays = {k: v.copy() for k, v in make_arrays().items()}
    landmarks = dict(reversed(list(make_landmarks().items())))
    write_log(
        second,
        MessageLog(roles=list(ROLES), metadata=reordered, landmarks=landmarks, **arrays),
    )
    assert first.read_bytes() == second.read_bytes()

    write_log(second, make_log(metadata={**METADATA, "seed": 8}))
    assert first.read_bytes() != second.read_bytes()


def test_missing_file(tmp_path):
    with raises_log_error("message log not found: .*absent.npz") as err:
        read_log(tmp_path / "absent.npz")
    one_line(err)


def test_truncated_file(tmp_path):
    path = tmp_path / "log.npz"
    write_log(path, make_log())
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with raises_log_error(r"log.npz: not a readable message log, truncated or corrupt") as err:
        read_log(path)
    assert "BadZipFile" in one_line(err)


def test_corrupt_bytes_inside_an_entry(tmp_path):
    path = tmp_path / "log.npz"
    write_log(path, make_log())
    data = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as archive:
        info = archive.getinfo("messages.npy")
    # Inside the compressed data of "messages" (past its local header).
    start = info.header_offset + 30 + len(info.filename) + 20 + 16
    data[start : start + 64] = bytes(64)
    path.write_bytes(bytes(data))
    with raises_log_error(r"log.npz: field 'messages' is unreadable") as err:
        read_log(path)
    one_line(err)


def test_missing_field(tmp_path):
    path = tmp_path / "log.npz"
    write_log(path, make_log())
    rewrite_npz(path, path, drop=("adjacency",))
    with raises_log_error(r"log.npz: missing field\(s\) adjacency$"):
        read_log(path)


def test_unexpected_field(tmp_path):
    path = tmp_path / "log.npz"
    write_log(path, make_log())
    rewrite_npz(path, path, scores=np.zeros(3))
    with raises_log_error(r"log.npz: unexpected field\(s\) scores"):
        read_log(path)


def test_wrong_shape_in_file(tmp_path):
    path = tmp_path / "log.npz"
    write_log(path, make_log())
    rewrite_npz(path, path, positions=np.zeros((3, 5, 4, 3), dtype=np.float32))
    with raises_log_error(
        r"log.npz: positions: expected shape \[episodes, steps, agents, 2\] = \(3, 5, 4, 2\), "
        r"got \(3, 5, 4, 3\)"
    ):
        read_log(path)


def test_bad_landmark_entries_in_file(tmp_path):
    path = tmp_path / "log.npz"
    log = make_log()
    write_log(path, log)
    rewrite_npz(path, path, **{"landmarks/projectile": log.landmarks["projectile"][..., :1]})
    with raises_log_error(r"log.npz: landmarks\['projectile'\]: expected shape .* got"):
        read_log(path)
    rewrite_npz(path, path, **{"landmarks/": log.landmarks["projectile"]})
    with raises_log_error(r"log.npz: landmarks: name '' must be a non-empty word"):
        read_log(path)


def test_wrong_dtype_in_file(tmp_path):
    path = tmp_path / "log.npz"
    log = make_log()
    write_log(path, log)
    rewrite_npz(path, path, messages=log.messages.astype(np.float64))
    with raises_log_error(r"log.npz: messages: expected dtype float32, got float64"):
        read_log(path)


@pytest.mark.parametrize(
    ("marker", "match"),
    [
        (
            "advcomm-message-log/2",
            r"message log format 'advcomm-message-log/2' is not supported \(this reader reads "
            r"'advcomm-message-log/3'; regenerate the log with dvc repro\)$",
        ),
        ("advcomm-message-log/4", r"message log format 'advcomm-message-log/4' is not supported"),
        ("advcomm-policy/1", r"not an advcomm message log \(format marker 'advcomm-policy/1'"),
        (np.int64(1), r"not an advcomm message log \(format marker dtype int64"),
    ],
)
def test_wrong_format_marker(tmp_path, marker, match):
    path = tmp_path / "log.npz"
    write_log(path, make_log())
    rewrite_npz(path, path, format=np.array(marker))
    with raises_log_error(f"log.npz: {match}") as err:
        read_log(path)
    assert str(path) in one_line(err)


def test_no_format_marker(tmp_path):
    path = tmp_path / "other.npz"
    np.savez_compressed(path, **make_arrays())
    with raises_log_error(r"other.npz: not an advcomm message log \(no 'format' entry\)"):
        read_log(path)


def test_pickled_roles_are_refused(tmp_path):
    path = tmp_path / "log.npz"
    write_log(path, make_log())
    rewrite_npz(path, path, roles=np.array(list(ROLES), dtype=object))
    with raises_log_error(r"log.npz: field 'roles' is unreadable \(ValueError: Object arrays"):
        read_log(path)


def test_bad_metadata_or_roles_in_file(tmp_path):
    path = tmp_path / "log.npz"
    write_log(path, make_log())
    rewrite_npz(path, path, metadata=np.array("{not json"))
    with raises_log_error(r"log.npz: field 'metadata' is not valid JSON"):
        read_log(path)
    write_log(path, make_log())
    rewrite_npz(path, path, metadata=np.array('{"scenario": "vip"}'))
    with raises_log_error(r"log.npz: metadata: missing required keys"):
        read_log(path)
    write_log(path, make_log())
    rewrite_npz(path, path, roles=np.array([[r] for r in ROLES]))
    with raises_log_error(r"log.npz: field 'roles' must be a 1-d unicode array"):
        read_log(path)


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (b"", "not a readable message log"),
        (b"not a zip file at all", "not a readable message log"),
        (None, r"not a message log \(a single .npy array"),
    ],
)
def test_foreign_files(tmp_path, content, match):
    path = tmp_path / "log.npz"
    if content is None:
        with open(path, "wb") as fh:
            np.save(fh, np.zeros(3))
    else:
        path.write_bytes(content)
    with raises_log_error(f"log.npz: {match}") as err:
        read_log(path)
    one_line(err)


def test_thesis_size_log_stays_under_100_mb(tmp_path):
    """100 episodes x 200 steps x 6 agents x 32 dims of smooth random walks, and both
    scenarios' landmarks (10 still targets, 4 VIP targets, 5 moving projectiles): ~17 MB."""
    arrays = make_arrays(episodes=100, steps=200, agents=6, message_dim=32, seed=3)
    assert arrays["adjacency"].mean() < 0.5  # sparse, as with a short comms range
    roles = ("cooperative",) * 5 + ("malicious",)
    landmarks = make_landmarks(100, 200, seed=3, target=10, vip_target=4, projectile=5)
    log = MessageLog(roles=roles, metadata=METADATA, landmarks=landmarks, **arrays)
    path = tmp_path / "thesis.npz"
    write_log(path, log)
    size = path.stat().st_size
    assert size < 100 * 1024**2, f"thesis-size log is {size / 1024**2:.1f} MiB"
    assert read_log(path) == log
