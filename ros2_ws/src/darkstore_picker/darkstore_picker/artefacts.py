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
    'ppo_picker.json': 'f6a79a2f650c3db58ebadb882878e9b6c082a30b167ce605508457fd35fcf5ce',
    'ppo_picker.onnx': '03b765fc23b49a55a0494faedd79bb21fcac737d1f49fded6354b9e020c6adf2',
    'ppo_picker.zip': '98d271b45271b2da78d53836b73c0391cff8c0c875c88871970d7b169523471d',
}
"""File name → SHA-256 hex digest."""
