# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""A node that refuses configure stops the bring-up at once, with the manager's reason."""

import time

from ros_harness import isolated_env

from darkstore_cli.graph import Graph
from darkstore_sim.env import default_layout


def test_a_picker_with_a_missing_model_fails_the_bring_up_at_once_with_the_reason(
        ros_domain, tmp_path):
    """The launcher's wait returns on the manager's report, not after its timeout.

    ``darkstore launch`` and ``demo`` wait through :meth:`Graph.wait_ready`.
    """
    layout = default_layout().save(tmp_path / 'layout.json')
    graph = Graph(overrides={'slotting_node': {'layout_file': str(layout)},
                             'picker_node': {'policy': 'ppo',
                                             'model_path': str(tmp_path / 'missing.onnx')}},
                  record=False, log_dir=tmp_path / 'logs',
                  env=isolated_env(ros_domain, tmp_path / 'home'))
    graph.start()
    try:
        t0 = time.monotonic()
        assert not graph.wait_ready(timeout=120)
        waited = time.monotonic() - t0
        assert 'configure picker_node failed' in graph.bring_up_error, graph.bring_up_error
        assert waited < 100, waited  # the report, not the 120 s timeout
        assert not graph.failed()    # the picker is up, unconfigured, to be configured again
        assert 'not found' in (tmp_path / 'logs' / 'picker_node.log').read_text()
    finally:
        graph.stop()
