"""End-to-end tests of the Catalyst adaptor, each run with DISPLAY unset (the program
starts its own Xvfb when it renders):

  images       `demvof run entry.toml --images` writes every built-in pipeline's images
               at t = 0, 0.1, 0.2, 0.3 s and the extracts at 0.3 s; the images are
               checked for content by pixel statistics (free surface, the three particle
               bands, the slice's colour map and surface line, the chart's line)
  user_script  a pipeline built in pvpython on the run's fields.xdmf and saved by
               ParaView's own "Save Catalyst State" code (version 2) runs unchanged
               with --catalyst and writes its PNG and VTP extracts
  live         a pvpython Catalyst Live client (tests/catalyst/live_client.py) receives
               the grid and the particles, pauses the run (its CPU time stops) and
               resumes it

Usage: python3 catalyst_tests.py {images|user_script|live} DEMVOF PVPYTHON OUT_DIR
"""
import glob
import json
import os
import shutil
import socket
import subprocess
import sys
import time

import numpy as np
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CASE = os.path.join(HERE, "entry.toml")
failures = []


def check(cond, what):
    print(("ok    " if cond else "FAIL  ") + what)
    if not cond:
        failures.append(what)


def headless_env():
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    return env


def run(cmd, **kw):
    print("$ " + " ".join(cmd), flush=True)
    return subprocess.run(cmd, env=headless_env(), capture_output=True, text=True, **kw)


def rgb(path):
    return np.asarray(Image.open(path).convert("RGB"), dtype=float) / 255.0


def fraction(img, mask):
    return float(mask.sum()) / (img.shape[0] * img.shape[1])


# ---------------------------------------------------------------------------
def test_images(demvof, out):
    r = run([demvof, "run", CASE, "--images", "--out", out], timeout=600)
    sys.stderr.write(r.stderr[-3000:])
    check(r.returncode == 0, "the --images run exits 0 (rc %d)" % r.returncode)
    check("started a virtual X server" in r.stderr, "with DISPLAY unset the run starts its own Xvfb")
    display = [l for l in r.stderr.splitlines() if "started a virtual X server" in l]
    if display:
        n = display[0].split("Xvfb :")[1].split(",")[0]
        check(not os.path.exists("/tmp/.X11-unix/X" + n), "the Xvfb of the run is gone after it (display :%s)" % n)
    images = os.path.join(out, "images")
    for name in ("free_surface", "mid_slice", "top_view", "chart"):
        frames = sorted(glob.glob(os.path.join(images, name + "_*.png")))
        check(len(frames) == 4, "%s: 4 images (t = 0, 0.1, 0.2, 0.3 s), found %d" % (name, len(frames)))
    last = lambda name: sorted(glob.glob(os.path.join(images, name + "_*.png")))[-1]
    first = lambda name: sorted(glob.glob(os.path.join(images, name + "_*.png")))[0]

    # free surface + particles: at t = 0 the lattice hangs above the water with its three
    # bands in view, at 0.3 s it lies spread on the bottom; the surface is light blue
    # (0.45, 0.7, 0.95) drawn at opacity 0.55
    for when, path in (("t = 0", first("free_surface")), ("t = 0.3 s", last("free_surface"))):
        img = rgb(path)
        R, G, B = img[..., 0], img[..., 1], img[..., 2]
        white = (R > 0.97) & (G > 0.97) & (B > 0.97)
        check(0.03 < 1 - fraction(img, white) < 0.9, "free_surface %s: not blank (%.3f of the pixels drawn)" % (when, 1 - fraction(img, white)))
        water = (B > 0.7) & (B - R > 0.15) & (G > 0.55) & (G < B)
        check(fraction(img, water) > 0.02, "free_surface %s: the free surface covers %.3f of the image (> 0.02)" % (when, fraction(img, water)))
        bottom = (B > 0.35) & (R < 0.25) & (G < 0.25) & (B - R > 0.25)
        middle = (R > 0.5) & (G > 0.4) & (B < 0.25) & (R - B > 0.35)
        top = (R > 0.45) & (G < 0.2) & (B < 0.2)
        for band, m in (("bottom (blue)", bottom), ("middle (yellow)", middle), ("top (red)", top)):
            check(int(m.sum()) > 30, "free_surface %s: particles of the %s band drawn (%d pixels)" % (when, band, int(m.sum())))

    img = rgb(last("mid_slice"))
    colours = len(np.unique((img * 31).astype(int).reshape(-1, 3), axis=0))
    check(colours > 60, "mid_slice: a colour map of the velocity (%d distinct colours)" % colours)
    black = (img.max(axis=2) < 0.12)
    check(int(black.sum()) > 150, "mid_slice: the free-surface line and arrows are drawn (%d black pixels)" % int(black.sum()))

    img = rgb(last("top_view"))
    R, G, B = img[..., 0], img[..., 1], img[..., 2]
    viridis = (G > 0.25) & (R < 0.95) & (np.abs(G - B) + np.abs(G - R) > 0.25)
    check(fraction(img, viridis) > 0.1, "top_view: the surface coloured by height fills %.3f (> 0.1)" % fraction(img, viridis))

    img = rgb(last("chart"))
    drawn = 1 - fraction(img, img.min(axis=2) > 0.97)
    check(0.005 < drawn < 0.5, "chart: axes and lines drawn (%.3f of the pixels)" % drawn)
    coloured = (img.max(axis=2) - img.min(axis=2)) > 0.4
    check(int(coloured.sum()) > 300, "chart: a coloured data line (%d pixels)" % int(coloured.sum()))

    movies = glob.glob(os.path.join(out, "movies", "*.mp4"))
    if shutil.which("ffmpeg"):
        check(len(movies) == 4 and all(os.path.getsize(m) > 1000 for m in movies), "ffmpeg made a movie of each pipeline (%d)" % len(movies))
    else:
        check("ffmpeg is not installed" in r.stderr and not movies, "without ffmpeg the run says so and makes no movie")
    for name in ("free_surface", "particles", "mid_slice", "top_view"):
        found = glob.glob(os.path.join(out, "extracts", name + "_*.vtp"))
        check(len(found) >= 1 and all(os.path.getsize(f) > 500 for f in found),
              "extract %s written at the extract times (%d files)" % (name, len(found)))


# ---------------------------------------------------------------------------
def test_user_script(demvof, pvpython, out):
    first = os.path.join(out, "first")
    r = run([demvof, "run", CASE, "--out", first, "--set", "time.end=0.1"], timeout=300)
    check(r.returncode == 0, "a run writes fields.xdmf to design a pipeline on")
    script = os.path.join(out, "user_state.py")
    r = run([pvpython, os.path.join(HERE, "export_state.py"), os.path.join(first, "fields.xdmf"), script], timeout=300)
    sys.stderr.write(r.stderr[-2000:])
    check(r.returncode == 0 and os.path.exists(script), "ParaView saves the Catalyst state")
    text = open(script).read() if os.path.exists(script) else ""
    check(text.startswith("# script-version: 2"), "the saved state is a version-2 Catalyst script")
    check("registrationName='fluid'" in text, "its source is the 'fluid' channel")
    second = os.path.join(out, "second")
    r = run([demvof, "run", CASE, "--out", second, "--set", "time.end=0.2", "--catalyst", script], timeout=300)
    sys.stderr.write(r.stderr[-2000:])
    check(r.returncode == 0, "demvof runs the saved state unchanged (rc %d)" % r.returncode)
    pngs = glob.glob(os.path.join(second, "datasets", "user_view_*.png"))
    vtps = glob.glob(os.path.join(second, "datasets", "user_surface_*.vtp"))
    check(len(pngs) == 3, "its PNG extractor wrote 3 images into the run's datasets/ (%d)" % len(pngs))
    check(len(vtps) == 3, "its VTP extractor wrote 3 surfaces into the run's datasets/ (%d)" % len(vtps))
    if pngs:
        img = rgb(sorted(pngs)[-1])
        check(len(np.unique((img * 31).astype(int).reshape(-1, 3), axis=0)) > 10, "the user's image has content")
    # a script that fails stops the run before its first step, naming the script
    broken = os.path.join(out, "broken.py")
    with open(broken, "w") as f:
        f.write("# script-version: 2.0\nfrom paraview.simple import *\nfluid = TrivialProducer(registrationName='fluid')\n"
                "raise RuntimeError('broken on purpose')\n")
    r = run([demvof, "run", CASE, "--out", os.path.join(out, "broken"), "--catalyst", broken], timeout=300)
    check(r.returncode == 2, "a failing script is bad input: exit code 2 (got %d)" % r.returncode)
    check(broken in r.stderr and "broken on purpose" in r.stderr and "step 1" not in r.stderr,
          "the error names the script and its Python error, and no step was taken")


# ---------------------------------------------------------------------------
def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))  # a bare machine may not resolve "localhost"
    port = s.getsockname()[1]
    s.close()
    return port


def test_live(demvof, pvpython, out):
    os.makedirs(out, exist_ok=True)
    port = free_port()
    result, pid_file = os.path.join(out, "live.json"), os.path.join(out, "sim.pid")
    client = subprocess.Popen([pvpython, os.path.join(HERE, "live_client.py"), str(port), result, pid_file, "240"],
                              env=headless_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    t0 = time.time()
    line = ""
    while "listening" not in line and time.time() - t0 < 60 and client.poll() is None:
        line = client.stdout.readline()
    check("listening" in line, "the ParaView client listens on port %d" % port)
    sim = subprocess.Popen([demvof, "run", CASE, "--out", os.path.join(out, "run"), "--live", "127.0.0.1:%d" % port,
                            "--set", "time.end=0.5"], env=headless_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    open(pid_file, "w").write(str(sim.pid))
    try:
        _, err = sim.communicate(timeout=400)
        client.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        sim.kill()
        client.kill()
        check(False, "the live run and the client finish within their time")
        return
    check(sim.returncode == 0, "the live run completes (rc %d)" % sim.returncode)
    if not os.path.exists(result):
        check(False, "the client wrote its result")
        return
    r = json.load(open(result))
    first = r.get("first", {})
    fluid, particles = first.get("fluid") or {}, first.get("particles") or {}
    check(r.get("connected", False), "the run connected to the client")
    check(fluid.get("cells") == 12 * 12 * 48, "the client received the fluid grid (%s cells)" % fluid.get("cells"))
    check({"alpha", "velocity", "pressure"} <= set(fluid.get("cell_arrays", [])), "with alpha, velocity, pressure")
    check(particles.get("points") == 256, "the client received the 256 particles (%s)" % particles.get("points"))
    check({"band", "diameter", "velocity", "id"} <= set(particles.get("point_arrays", [])), "with band, diameter, velocity, id")
    check(r.get("paused_cpu_s", 99) < 0.3, "paused from the client, the run used %.2f s of CPU in 3 s (< 0.3)" % r.get("paused_cpu_s", 99))
    t_p = (r.get("paused_at") or {}).get("time", -1)
    t_r = (r.get("resumed") or {}).get("time", -1)
    check(t_r > t_p >= 0, "resumed, the run goes on (data at t = %.2f s, then %.2f s)" % (t_p, t_r))
    check(r.get("closed", False), "the connection closes at the end of the run")


def main():
    what, demvof, pvpython, out = sys.argv[1:5]
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    {"images": lambda: test_images(demvof, out), "user_script": lambda: test_user_script(demvof, pvpython, out),
     "live": lambda: test_live(demvof, pvpython, out)}[what]()
    print("%d failure(s)" % len(failures))
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
