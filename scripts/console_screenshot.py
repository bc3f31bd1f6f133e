# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Take the README's screenshot of the console (``docs/console.png``) from a real run.

Run in the ROS environment (``source env.sh``)::

    python scripts/console_screenshot.py [--out docs/console.png] [--seconds 20]

Brings up the graph (optimal router; slotted from generated orders) and the console on
an isolated DDS domain,
keeps a few pick-lists open for ``--seconds`` so the queue, trail and charts fill,
and photographs the page as the admin sees it in headless Chromium.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
import tempfile

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'tests'))
sys.path.insert(0, str(ROOT / 'ros2_ws' / 'src' / 'darkstore_console'))

from console_harness import ConsoleGraph, launch_chromium, Load  # noqa: E402
from playwright.sync_api import sync_playwright  # noqa: E402
from ros_harness import RosClient  # noqa: E402


def main() -> int:
    """Run the graph, fill the page, write the PNG."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', type=Path, default=ROOT / 'docs' / 'console.png')
    ap.add_argument('--seconds', type=float, default=20.0, help='run time before the shot')
    ns = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix='console_shot_') as tmp:
        cg = ConsoleGraph(Path(tmp), console_params={'foxglove_port': -1}, slot_generated=True)
        cg.start(timeout=240)  # slotting generated orders takes a while on a busy machine
        client = RosClient(cg.domain, 'console_screenshot')
        try:
            load = Load(client, cg.skus, outstanding=4)
            client.spin_until(lambda: load.pub.get_subscription_count() >= 2, 30)
            with sync_playwright() as p:
                browser = launch_chromium(p)
                page = browser.new_context(viewport={'width': 1400, 'height': 1180}).new_page()
                page.goto(cg.page_url('admin'))
                page.wait_for_function('window.darkstore.state', timeout=30000)
                load.run_for(ns.seconds / 2)
                status, _ = cg.request('/api/pick_lists', 'operator',
                                       {'id': 'from-the-console', 'skus': cg.skus[:4]})
                if status != 202:
                    raise RuntimeError(f'submitting through the console answered {status}')
                load.run_for(ns.seconds / 2)
                page.wait_for_function(
                    'window.darkstore.state.robots.some((r) => r.trail.length > 3)',
                    timeout=30000)
                ns.out.parent.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(ns.out), full_page=False)
                browser.close()
        finally:
            client.close()
            cg.stop()
    print(f'wrote {ns.out} ({load.completed} pick-lists completed during the run)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
