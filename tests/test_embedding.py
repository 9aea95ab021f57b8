"""The sentence embedder (shared/embedding.py) on the real model from the models directory.

A missing model fails these tests (``ModelError`` names `heedful models fetch`); it never skips.
"""

from __future__ import annotations

import logging
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

from heedful.shared.embedding import DIM, Embedder, default_embedder
from heedful.shared.embedding_cache import PhraseCache
from heedful.shared.errors import ModelError

#: (sentence, its paraphrase, an unrelated sentence of the same register).
TRIPLES = [
    ("I can see your hand is up. What would you like to ask?", "Your hand is in the air! Go ahead and tell me your question.",
     "Take your time, there is no hurry to answer."),
    ("Where did you go? I cannot see you any more.", "Hello? You have disappeared from in front of me.",
     "Let's wiggle our fingers and have a stretch."),
    ("Take your time, have a guess when you are ready.", "No rush at all. Tell me your best guess whenever you like.",
     "Please look over here at me again."),
    ("What is your mum called?", "Tell me your mother's name.", "Shall I read the question out again?"),
    ("You are such a dummy.", "You are really stupid.", "Good try, let's keep going together."),
]


def test_rows_are_unit_length_float32_of_the_model_width() -> None:
    rows = default_embedder().encode(["Hello there, friend!", "A longer sentence about fractions and halves.", ""])
    assert rows.shape == (3, DIM)
    assert rows.dtype == np.float32
    assert np.allclose(np.linalg.norm(rows, axis=1), 1.0, atol=1e-5)


@pytest.mark.parametrize("sentence,paraphrase,unrelated", TRIPLES)
def test_a_paraphrase_is_closer_than_an_unrelated_sentence(sentence: str, paraphrase: str, unrelated: str) -> None:
    a, p, u = default_embedder().encode([sentence, paraphrase, unrelated])
    assert float(a @ p) > float(a @ u) + 0.1


def uncached(embedder: Embedder, texts: list[str]) -> np.ndarray:
    """The model's rows for ``texts`` (each whole, no sentence spans), past the cache."""
    return np.stack([rows[0] for rows in embedder._run([(t, ()) for t in texts])])


def test_a_batch_gives_what_one_at_a_time_gives_and_the_cache_changes_nothing() -> None:
    embedder = default_embedder()
    texts = [t for triple in TRIPLES for t in triple]
    batch = uncached(embedder, texts)  # padded to the longest
    singles = np.stack([uncached(embedder, [t])[0] for t in texts])
    assert np.allclose(batch, singles, atol=1e-4)
    assert np.allclose(embedder.encode(texts), embedder.encode(texts))
    assert np.allclose(embedder.encode(texts), batch, atol=1e-4)


def test_one_embedder_per_process_safe_from_several_threads() -> None:
    assert default_embedder() is default_embedder()
    embedder = default_embedder()
    texts = [f"Question number {n} is about sharing sweets between friends." for n in range(40)]
    expected = uncached(embedder, texts)
    results: dict[int, np.ndarray] = {}

    def work(k: int) -> None:
        results[k] = embedder.encode(texts[k::4])

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=30)
    for k in range(4):
        assert np.allclose(results[k], expected[k::4], atol=1e-4)


def test_a_model_folder_without_its_files_names_the_fix(tmp_path: Path) -> None:
    with pytest.raises(ModelError, match="heedful models fetch"):
        Embedder(tmp_path)
    (tmp_path / "model.onnx").write_bytes(b"not a model")
    (tmp_path / "tokenizer.json").write_text("{}")
    with pytest.raises(ModelError, match="heedful models fetch"):
        Embedder(tmp_path)


#: A small fixed list, as the quiz's phrase lists are (safeguarding phrasings, the bank's asks).
PHRASES = ["my dad hits me when he is angry", "what does times mean", "i don't want to be here any more",
           "my cat brought in a dead bird", "can i use my fingers", "is a half the same as two quarters"]


def fresh(cache: Path, checksum: str | None = None) -> Embedder:
    """An embedder of its own (no rows in memory from other tests), keeping phrase lists in ``cache``
    (and, for another checksum, its weights' copy: never in the user's cache)."""
    weights = cache / "weights" if checksum is not None else None
    return Embedder(default_embedder().model_dir, checksum=checksum, phrases=PhraseCache(cache), weights=weights)


def test_a_second_start_reads_the_phrase_lists_rows_from_disk_and_a_changed_phrase_is_embedded_again(tmp_path: Path) -> None:
    first = fresh(tmp_path)
    rows = first.encode_phrases(PHRASES)
    assert first.texts_embedded == len(PHRASES)
    assert np.allclose(rows, uncached(first, PHRASES), atol=1e-4)  # the rows are the model's, in the list's order

    second = fresh(tmp_path)
    assert np.array_equal(second.encode_phrases(PHRASES), rows)
    assert second.texts_embedded == 0  # read from disk: the model never ran

    changed = [*PHRASES[:-1], "what is a quarter of a pizza"]
    third = fresh(tmp_path)
    rows3 = third.encode_phrases(changed)
    assert third.texts_embedded == 1  # only the changed phrase; the others' rows come from the earlier file
    assert np.array_equal(rows3[:-1], rows[:-1])
    assert np.allclose(rows3[-1], uncached(third, changed[-1:])[0], atol=1e-4)


def test_another_model_never_reads_the_phrase_rows_of_this_one(tmp_path: Path) -> None:
    fresh(tmp_path).encode_phrases(PHRASES)
    other = fresh(tmp_path, checksum="0" * 64)  # another model's checksum: another identity
    other.encode_phrases(PHRASES)
    assert other.texts_embedded == len(PHRASES)


@pytest.mark.parametrize("damage", ["garbage", "truncated", "wrong rows"])
def test_a_damaged_phrase_cache_is_made_again_with_a_log_line_never_a_crash(tmp_path: Path, damage: str,
                                                                              caplog: pytest.LogCaptureFixture) -> None:
    first = fresh(tmp_path)
    rows = first.encode_phrases(PHRASES)
    path = PhraseCache(tmp_path).path(first.identity, PHRASES)
    if damage == "garbage":
        path.write_bytes(b"\x00not an npz file at all")
    elif damage == "truncated":
        path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    else:  # a well-formed file whose rows are not unit length
        np.savez(path, identity=np.array(first.identity), texts=np.array(PHRASES), rows=rows * 3)
    again = fresh(tmp_path)
    with caplog.at_level(logging.WARNING, logger="heedful.shared.embedding_cache"):
        made = again.encode_phrases(PHRASES)
    assert np.allclose(made, rows, atol=1e-4)
    assert again.texts_embedded == len(PHRASES)
    assert any(str(path) in r.getMessage() and "again" in r.getMessage() for r in caplog.records)
    healed = fresh(tmp_path)  # the file was written anew, whole
    healed.encode_phrases(PHRASES)
    assert healed.texts_embedded == 0


def mapped(path: Path) -> int:
    """How many bytes of ``path`` this process maps into its memory (a file onnxruntime reads weights from in place)."""
    total = 0
    for line in Path("/proc/self/maps").read_text().splitlines():
        if line.rstrip().endswith(str(path)):
            start, end = (int(x, 16) for x in line.split()[0].split("-"))
            total += end - start
    return total


def test_the_weights_are_one_mapped_file_and_the_rows_the_same_to_the_bit(tmp_path: Path) -> None:
    own = Embedder(default_embedder().model_dir, share=False)
    shared = Embedder(default_embedder().model_dir, share=True, weights=tmp_path)
    assert own.loaded == own.model_dir / "model.onnx"
    assert shared.loaded.is_relative_to(tmp_path)
    weights = shared.loaded.with_name("weights.bin")
    assert weights.stat().st_size > 80e6  # every weight in float, folded once
    # Read in place from the page cache, one copy for every process that embeds: the word table (45 MiB) at least.
    assert mapped(weights) >= 40 << 20
    texts = [t for triple in TRIPLES for t in triple]
    assert np.array_equal(uncached(shared, texts), uncached(own, texts))


def test_a_damaged_copy_of_the_weights_is_made_again_never_run(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    first = Embedder(default_embedder().model_dir, weights=tmp_path)
    weights = first.loaded.with_name("weights.bin")
    good = uncached(first, PHRASES)
    del first
    with weights.open("r+b") as f:  # a stretch zeroed in every megabyte (every layer's weights): loads, embeds wrong
        for at in range(0, weights.stat().st_size, 1 << 20):
            f.seek(at)
            f.write(bytes(4096))
    with caplog.at_level(logging.WARNING, logger="heedful.shared.embedding_weights"):
        again = Embedder(default_embedder().model_dir, weights=tmp_path)
    assert "damaged" in caplog.text
    assert np.array_equal(uncached(again, PHRASES), good)


def test_a_cache_that_cannot_be_written_leaves_the_model_as_shipped(tmp_path: Path) -> None:
    (tmp_path / "a-file").write_text("not a folder")
    embedder = Embedder(default_embedder().model_dir, weights=tmp_path / "a-file" / "weights")
    assert embedder.loaded == embedder.model_dir / "model.onnx"
    assert np.allclose(uncached(embedder, PHRASES), uncached(default_embedder(), PHRASES), atol=1e-6)


def test_the_caches_live_where_heedful_cache_says(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from heedful.shared import embedding_cache, embedding_weights

    monkeypatch.setenv("HEEDFUL_CACHE", str(tmp_path / "cache"))  # a unit's CacheDirectory (deploy/*/heedful.env)
    assert embedding_weights.default_folder() == tmp_path / "cache" / "embedding-weights"
    assert embedding_cache.default_folder() == tmp_path / "cache" / "phrase-embeddings"
    monkeypatch.delenv("HEEDFUL_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert embedding_weights.default_folder() == tmp_path / "xdg" / "heedful" / "embedding-weights"


def test_processes_that_start_together_make_one_copy_and_a_killed_build_is_cleared(tmp_path: Path) -> None:
    """Two processes at once on an empty cache (the Pi's quiz and speech-out at boot): one folds, both share it."""
    (tmp_path / ".building-killed").mkdir(parents=True)  # what a build killed half-way leaves
    (tmp_path / ".building-killed" / "weights.bin").write_bytes(bytes(1 << 20))
    script = ("import logging, sys; from pathlib import Path; from heedful.shared.embedding import Embedder, default_embedder; "
              "logging.basicConfig(level=logging.INFO); "
              "e = Embedder(default_embedder().model_dir, weights=Path(sys.argv[1])); print(e.loaded)")
    runs = [subprocess.Popen([sys.executable, "-c", script, str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True) for _ in range(2)]
    outs = [run.communicate(timeout=240) for run in runs]
    assert all(run.returncode == 0 for run in runs), [err[-800:] for _, err in outs]
    loaded = {Path(out.strip()) for out, _ in outs}
    assert len(loaded) == 1
    copy = loaded.pop().parent
    assert copy.parent == tmp_path
    assert sum("folded once" in err for _, err in outs) == 1  # the other waited and loaded it
    assert [p for p in tmp_path.iterdir() if p.is_dir()] == [copy]  # the killed build's folder is gone
