# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""SHA-256 of every shipped artefact in ``share/darkstore_picker/models/``.

Written by ``python -m training.export`` (never by hand). A shipped file is
checked against this table before it is read (:func:`darkstore_picker.policy.load_model_card`);
the digests live in the package, not in a file beside the model.
"""

SHA256: dict[str, str] = {
    'paper_picker.json': '9b308fdf4015e925c13c738d2aab15bd540748dba99ac589e7c6ab3ac7462b20',
    'paper_picker.onnx': '9a8365b8e41eae78d86cabb6d81e01c5c1e2b1ce7b72211e6bb44199239206f4',
    'paper_picker.zip': '3b8cfdd169c4bb324081586439caec0a55e6ceb7e3dc3acbdf8a36ac5bad3bd8',
    'ppo_picker.json': 'a303a085de15f718fb5b7fe30e65362b85a288fc2b7cbc3d355f0dc72cdf6a5b',
    'ppo_picker.onnx': 'e2cd5d06b1be6b19a749a9c684eb42f5a1f78ca8852f95bce4f33a85b1d48c2c',
    'ppo_picker.zip': '2491348c4713e79fe15789bb107928c95aa315d672a3c6836aea1d0468a40c00',
}
"""File name → SHA-256 hex digest."""
