"""Peduncle Studio from Python: find the peduncle of a sweet pepper in RGB-D point clouds.

The same core as the ``peduncle`` command line and the ``peduncle-studio`` app (Sa et al.,
IEEE RA-L 2017: HSV + FPFH per point, an RBF SVM, precision-recall AUC)::

    import peduncle
    cloud = peduncle.read_cloud("sample_01_red.ply")         # xyz, rgb, labels, scores: numpy
    cfg = peduncle.config("paper"); cfg.max_samples = 5000
    model = peduncle.train(["sample_01_red.ply"], cfg)        # or peduncle.Model.load(path)
    scored = model.score(cloud)                               # the model's own preprocessing
    print(peduncle.evaluate(scored["scores"], scored["cloud"].labels))  # as `evaluate --json`

Long calls release the GIL and take ``progress=callback(fraction, message)``; a callback that
returns False cancels (peduncle.Error with kind "cancelled"). Errors are ``peduncle.Error`` with
``file``, ``reason`` and ``kind``.
"""

from ._peduncle import (  # noqa: F401
    Cloud,
    DetectorConfig,
    Error,
    FeatureConfig,
    Model,
    PreprocessConfig,
    __version__,
    config,
    cutpose,
    evaluate,
    evaluate_model,
    features,
    generate,
    load_dataset,
    pr_curve,
    preprocess,
    read_cloud,
    train,
    write_cloud,
    write_labels_in_place,
)

__all__ = [
    "Cloud",
    "DetectorConfig",
    "Error",
    "FeatureConfig",
    "Model",
    "PreprocessConfig",
    "config",
    "cutpose",
    "evaluate",
    "evaluate_model",
    "features",
    "generate",
    "load_dataset",
    "pr_curve",
    "preprocess",
    "read_cloud",
    "train",
    "write_cloud",
    "write_labels_in_place",
]
