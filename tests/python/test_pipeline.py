"""The module against the command line: the same numbers from the same core."""

import threading
import time

import numpy as np
import pytest

import peduncle
from conftest import MANIFEST, SAMPLE, cli_json, run_cli


def score_by_hand(model, path):
    """read -> preprocess -> features -> decision, each step from the module."""
    cloud = peduncle.read_cloud(path)
    prepared, source_to_out = peduncle.preprocess(cloud, model.preprocess)
    assert source_to_out.shape == (len(cloud),)
    assert source_to_out.max() == len(prepared) - 1
    f = peduncle.features(prepared, model.features)
    assert f.shape == (len(prepared), model.dimension) and f.dtype == np.float32
    return model.decision(f), prepared.labels


def test_evaluate_equals_the_cli_json_on_the_sample(model_path, split):
    _, test = split
    model = peduncle.Model.load(str(model_path))
    scores, labels = zip(*(score_by_hand(model, c["path"]) for c in test))
    ours = peduncle.evaluate(np.concatenate(scores), np.concatenate(labels))
    cli = cli_json("evaluate", "--model", model_path, "--dataset", MANIFEST, "--split", "50-50",
                   "--json")
    assert set(ours) == set(cli)
    assert ours["points"] == cli["points"] and ours["positives"] == cli["positives"]
    assert cli["positives"] > 0
    for key in ("auc_pr", "average_precision", "best_f1", "threshold_at_best_f1"):
        assert ours[key] == pytest.approx(cli[key], abs=1e-6), key
    # And core's whole evaluate path, called from Python.
    whole = peduncle.evaluate_model(model, [c["path"] for c in test])
    assert whole == pytest.approx(cli, abs=1e-12)


def test_model_score_matches_predict(model_path, tmp_path):
    model = peduncle.Model.load(str(model_path))
    path = SAMPLE / "sample_04_green.ply"
    scored = model.score(peduncle.read_cloud(str(path)))
    assert len(scored["source_scores"]) == cli_json("info", path, "--json")["points"]
    # `predict` writes the preprocessed cloud with its scores.
    out = tmp_path / "scored.ply"
    rc, _, err = run_cli("predict", "--model", model_path, "--in", path, "--out", out)
    assert rc == 0, err
    predicted = peduncle.read_cloud(str(out))
    assert np.array_equal(predicted.xyz, scored["cloud"].xyz)
    np.testing.assert_allclose(predicted.scores, scored["scores"], atol=1e-6)
    # Every input point got its voxel's score; the points SOR removed have none.
    kept = scored["source_to_out"] >= 0
    assert 0 < kept.sum() < len(kept)
    np.testing.assert_array_equal(scored["source_scores"][kept],
                                  scored["scores"][scored["source_to_out"][kept]])
    assert np.isnan(scored["source_scores"][~kept]).all()


def test_trained_model_round_trips_and_matches_the_cli_model(model_path, split, tmp_path):
    train, test = split
    cli_model = tmp_path / "cli.model"
    j = cli_json("train", "--dataset", MANIFEST, "--split", "50-50", "--max-samples", 4000,
                 "--out", cli_model, "--json")
    ours = peduncle.Model.load(str(model_path))
    theirs = peduncle.Model.load(str(cli_model))
    assert ours.support_vectors == theirs.support_vectors == j["support_vectors"]
    assert ours.training["points"] == j["train_points"]
    f = peduncle.features(peduncle.preprocess(peduncle.read_cloud(test[0]["path"]))[0])
    np.testing.assert_allclose(ours.decision(f), theirs.decision(f), atol=1e-5)
    again = tmp_path / "again.model"
    ours.save(str(again))
    np.testing.assert_array_equal(peduncle.Model.load(str(again)).decision(f), ours.decision(f))


def test_train_on_clouds_in_memory_with_progress():
    seen = []
    cloud = peduncle.read_cloud(str(SAMPLE / "sample_01_red.ply"))
    cfg = peduncle.config("paper")
    cfg.max_samples = 1500
    model = peduncle.train([cloud], cfg, progress=lambda f, msg: seen.append((f, msg)))
    assert model.training["points"] == 1500
    assert seen, "the callback was never called"
    assert all(0.0 <= f <= 1.0 for f, _ in seen)
    assert all(isinstance(m, str) for _, m in seen)


def test_progress_returning_false_cancels():
    cloud = peduncle.read_cloud(str(SAMPLE / "sample_02_red.ply"))
    with pytest.raises(peduncle.Error) as e:
        peduncle.features(cloud, "hsv,fpfh", progress=lambda f, m: False)
    assert e.value.kind == "cancelled"


def test_progress_callback_exception_propagates():
    cloud = peduncle.read_cloud(str(SAMPLE / "sample_02_red.ply"))

    def boom(fraction, message):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        peduncle.features(cloud, progress=boom)


def test_long_calls_release_the_gil():
    """Two threads computing features at the same time overlap only if the GIL is released."""
    cloud = peduncle.read_cloud(str(SAMPLE / "sample_03_green.ply"))
    barrier = threading.Barrier(2)
    spans = [None, None]

    def work(i):
        barrier.wait()
        start = time.perf_counter()
        peduncle.features(cloud, peduncle.FeatureConfig("hsv,fpfh"))
        spans[i] = (start, time.perf_counter())

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    (a0, a1), (b0, b1) = spans
    assert max(a0, b0) < min(a1, b1), f"the calls ran one after the other: {spans}"


def test_features_match_the_cli_csv(tmp_path):
    path = SAMPLE / "sample_05_mixed.ply"
    out = tmp_path / "f.csv"
    rc, _, err = run_cli("features", "--in", path, "--out", out)
    assert rc == 0, err
    header = out.read_text().splitlines()[0].split(",")
    table = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    cfg = peduncle.FeatureConfig()
    cols = [header.index(c) for c in cfg.columns]
    prepared, _ = peduncle.preprocess(peduncle.read_cloud(str(path)))
    ours = peduncle.features(prepared, cfg)
    assert ours.shape[0] == table.shape[0]
    np.testing.assert_allclose(ours, table[:, cols], rtol=1e-4, atol=1e-4)
