#!/usr/bin/python3
"""Makes a report from a tiny real sweep and checks what a reader would see.

1. ramone-coordinator runs tests/integration/data/tiny-sweep.textproto (two speeds,
   short episodes, one or two generations) on local threads.
2. scripts/report turns the run directory into figures, gaits and report.html.
3. Every PNG and GIF is a valid image of sensible size; report.html references
   only files that exist.
4. Headless Chromium loads report.html; the page's own load check reports that
   every image decoded (no missing image).

Usage: report_test.py SOURCE_DIR BIN_DIR WORK_DIR
"""

import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile


def check(condition, message):
    if not condition:
        print(f"FAIL: {message}", file=sys.stderr)
        sys.exit(1)


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    check(head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG")
    width, height = struct.unpack(">II", head[16:24])
    return width, height


def gif_info(path):
    with open(path, "rb") as f:
        data = f.read()
    check(data[:6] in (b"GIF87a", b"GIF89a"), f"{path} is not a GIF")
    width, height = struct.unpack("<HH", data[6:10])
    frames = data.count(b"\x21\xf9\x04")  # one graphic control extension per frame
    return width, height, frames


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def main():
    source, bin_dir, work = sys.argv[1:4]
    run_dir = os.path.join(work, "tiny-run")
    shutil.rmtree(run_dir, ignore_errors=True)
    os.makedirs(work, exist_ok=True)

    # 1. a tiny real run
    subprocess.run([os.path.join(bin_dir, "ramone-coordinator"), "--config",
                    os.path.join(source, "tests", "integration", "data", "tiny-sweep.textproto"),
                    "--out", run_dir, "--local-threads", "2"], check=True)

    # 2. the report, with short gait traces
    subprocess.run([os.path.join(source, "scripts", "report"), run_dir, "--episode",
                    os.path.join(bin_dir, "ramone-episode"), "--gait-speeds", "0.4,0.5",
                    "--duration", "2.0"], check=True)

    # 3. valid images of sensible size
    for name in ("cot_vs_speed.png", "speed_error_vs_speed.png", "convergence.png",
                 "gains_vs_speed.png", "gait_0.4.png", "gait_0.5.png"):
        path = os.path.join(run_dir, name)
        check(os.path.isfile(path), f"{name} was not written")
        w, h = png_size(path)
        check(300 <= w <= 4000 and 200 <= h <= 4000, f"{name} is {w}x{h}")
        check(os.path.getsize(path) > 5000, f"{name} is only {os.path.getsize(path)} bytes")
    for name in ("gait_0.4.gif", "gait_0.5.gif"):
        w, h, frames = gif_info(os.path.join(run_dir, name))
        check(200 <= w <= 2000 and 100 <= h <= 2000, f"{name} is {w}x{h}")
        check(frames >= 10, f"{name} has only {frames} frames")

    page_path = os.path.join(run_dir, "report.html")
    with open(page_path) as f:
        page = f.read()
    refs = re.findall(r'(?:src|href)="([^"#]+)"', page)
    check(len(refs) >= 8, f"report.html references only {len(refs)} files")
    for ref in refs:
        check("://" not in ref and not ref.startswith("/"), f"report.html links outside: {ref}")
        check(os.path.isfile(os.path.join(run_dir, ref)), f"report.html references missing {ref}")
    check("tiny-sweep" in page or "seed" in page, "report.html does not show the resolved config")

    # 4. headless Chromium renders it with no missing image
    chromium = find_chromium()
    check(chromium is not None, "chromium is not installed (scripts/setup installs it)")
    profile = tempfile.mkdtemp(prefix="report-chromium-")
    try:
        dom = subprocess.run(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", f"--user-data-dir={profile}", "--virtual-time-budget=10000",
             "--dump-dom", "file://" + os.path.abspath(page_path)],
            capture_output=True, text=True, timeout=120).stdout
    finally:
        shutil.rmtree(profile, ignore_errors=True)
    images = re.search(r'data-images="(\d+)"', dom)
    missing = re.search(r'data-missing-images="(\d+)"', dom)
    check(images is not None and missing is not None, "the page's image check did not run")
    check(int(images.group(1)) >= 8, f"Chromium saw only {images.group(1)} images")
    check(missing.group(1) == "0", f"Chromium found {missing.group(1)} missing images")
    # 5. a committed co-design run with a final selection: the table shows each speed's pick
    lean = os.path.join(work, "codesign-push-lean")
    shutil.rmtree(lean, ignore_errors=True)
    shutil.copytree(os.path.join(source, "docs", "codesign-push-lean"), lean,
                    ignore=shutil.ignore_patterns("*.png", "*.gif", "*.html"))
    # docs/ leaves out the evaluation log (tens of MB); the table needs only results.json.
    with open(os.path.join(lean, "evaluations.csv"), "w") as f:
        f.write("speed,kind,generation,index,task_id,cost,told_cost\n")
    subprocess.run([os.path.join(source, "scripts", "report"), lean, "--episode",
                    os.path.join(bin_dir, "ramone-episode"), "--gait-speeds", "0.5",
                    "--duration", "1.0"], check=True)
    with open(os.path.join(lean, "report.html")) as f:
        lean_page = f.read()
    with open(os.path.join(lean, "results.json")) as f:
        lean_speeds = json.load(f)["speeds"]
    check("<h2>Final selection</h2>" in lean_page, "no final selection table")
    for e in lean_speeds:
        s = e["robust"]["selection"]
        c = s["candidates"][s["pick"]]
        bold = f'<b>{c["generation"]}: {c["selection"]["walking"]}/{c["selection"]["scenarios"]}</b>'
        check(bold in lean_page, f"speed {e['speed']}: the pick {bold} is not shown")
    check("<h2>Final selection</h2>" not in page, "a run without a selection shows the table")
    print(f"report ok: {len(refs)} files referenced, {images.group(1)} images rendered")


if __name__ == "__main__":
    main()
