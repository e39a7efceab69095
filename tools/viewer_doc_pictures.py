"""Regenerate the viewer pictures in docs/images (run from the repository root).

    .venv/bin/python tools/viewer_doc_pictures.py envelope docs/images/viewer-envelope.png
    .venv/bin/python tools/viewer_doc_pictures.py zones docs/images/viewer-zones.png ZONES_DIR effort
    .venv/bin/python tools/viewer_doc_pictures.py motion docs/images/viewer-motion.png MOTION.json 0.45

ZONES_DIR from `vitruvian zones examples/workspace/zones_coarse.yaml -o ZONES_DIR`, MOTION.json
from `vitruvian motion examples/motion/reach_21dof.yaml -o MOTION.json`; the last argument is
the measure shown (zones) or the time shown [s] (motion). Needs Debian's chromium.
"""
import sys, time
from playwright.sync_api import sync_playwright
from vitruvian.viewer import ViewerApp
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
which = sys.argv[1]; out = sys.argv[2]
if which == "envelope":
    app = ViewerApp("examples/tasks/seated_dashboard_reach.yaml", port=0, envelope=True)
    app.envelope.wait(120); cam = ((3.0, -2.7, 2.35), (0.3, -0.2, 0.95)); tabname = "Workspace"
elif which == "zones":
    app = ViewerApp("examples/workspace/zones_coarse.yaml", port=0, zones=sys.argv[3])
    app.zones.set_measure(sys.argv[4]); app.panel.workspace.zones_changed()
    cam = ((2.5, -3.0, 2.35), (0.3, -0.3, 1.05)); tabname = "Workspace"
else:
    app = ViewerApp("examples/motion/reach_21dof.yaml", port=0, motion=sys.argv[3])
    cam = ((2.2, -2.1, 1.75), (0.3, -0.15, 1.0)); tabname = "Motion"
app.session.wait_compiled(300); app.wait_idle()
with sync_playwright() as p:
    b = p.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS, headless=True)
    pg = b.new_page(viewport={"width": 1280, "height": 760})
    before = set(app.server.get_clients())
    pg.goto(app.url); pg.wait_for_selector("#vt-status"); pg.wait_for_selector("canvas")
    time.sleep(3)
    client = [c for k, c in app.server.get_clients().items() if k not in before][0]
    client.camera.position, client.camera.look_at = cam
    pg.get_by_role("tab", name=tabname).click(); time.sleep(1)
    if which == "motion":
        app.player.seek(float(sys.argv[4]))
        time.sleep(1)
        pg.locator(".uplot").first.scroll_into_view_if_needed()
    if which == "zones":
        pg.get_by_text("Cut planes", exact=True).first.scroll_into_view_if_needed()
    for _ in range(3):
        try:
            pg.locator("#webgl-software-rendering button").first.click(timeout=2000)
        except Exception:
            break
        time.sleep(1)
    time.sleep(4)
    pg.screenshot(path=out)
    b.close()
app.close()
