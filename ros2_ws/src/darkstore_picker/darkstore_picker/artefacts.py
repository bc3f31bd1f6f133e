# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""SHA-256 of every shipped artefact in ``share/darkstore_picker/models/``.

Written by ``python -m training.export`` (never by hand). A shipped file is
checked against this table before it is read (:func:`darkstore_picker.policy.load_model_card`);
the digests live in the package, not in a file beside the model.
"""

SHA256: dict[str, str] = {
    'dagger_picker.json': 'db116d97874f0c73f340d3ae6add94c4938e6ea66c7f0c8b284567eb99bf0555',
    'dagger_picker.onnx': '280757b7f6dde0a9c1fc115ffde24cce94f37f8f262e1a1c9ba06058a5240370',
    'mappo_fleet.json': '5a753ff6e47b832e26090d1d0888ac23e3605954f1392ce14c7e260442fbda87',
    'mappo_fleet.onnx': '0627e96b5c91169d319b2781af0b34a2054d669af6bf4be5303b5155de5ff5bc',
    'mappo_fleet.zip': '817e60cf249df8f78d29d4b7f9b6da935e08670203090aa5ae9098a111af9253',
    'paper_picker.json': '9b308fdf4015e925c13c738d2aab15bd540748dba99ac589e7c6ab3ac7462b20',
    'paper_picker.onnx': '9a8365b8e41eae78d86cabb6d81e01c5c1e2b1ce7b72211e6bb44199239206f4',
    'paper_picker.zip': '3b8cfdd169c4bb324081586439caec0a55e6ceb7e3dc3acbdf8a36ac5bad3bd8',
    'ppo_picker.json': '2f17a3f845cb13c3405566511a8555b0d315ab18399d01039608e7dc8903cc10',
    'ppo_picker.onnx': '69a1bb9ceb0242c80adaed204b610af1684531282272e8be0cd93da4f1a578d9',
    'ppo_picker.zip': '9d1f1859cdf3c13147a0702a602ed87688b25450bead1a3e5b988143221de59b',
}
"""File name → SHA-256 hex digest."""
