#!/usr/bin/python3
"""Checks that frlq HTML reports render in headless Chromium (standard library only).

For each page, one Chromium run (file://, no network) dumps the DOM after the scripts ran and
takes a screenshot; the page passes when
  * dom:        <body> carries data-charts-rendered equal to data-charts-expected and to the
                number of <canvas class="frlq-chart"> in the file, and no data-chart-errors;
  * console:    Chromium logged no console message with "Uncaught" or "error" in it;
  * screenshot: the PNG (decoded here with zlib/struct) is not blank: > 1 % non-white pixels,
                >= 16 distinct colours, and chart ink (pixels of each of the first two palette
                colours of html_report.cc that the page's chart data names) present, i.e.
                curves were actually drawn;
  * content:    (with --expect-text) the DOM after the scripts ran contains each given text,
                e.g. a section's heading or a chart's title (its canvas aria-label).

Usage:
  check_report_in_browser.py PAGE.html [...]            check pages; exit 0 iff all pass
  check_report_in_browser.py --self-test --sample-program PROG --work-dir DIR
      runs PROG DIR (tests/report/report_browser_sample.cc), requires good.html and
      one_series.html (one chart, one colour) to pass and each
      deliberately broken page to fail in the check that should catch it (proves the checker
      detects a missing or throwing chart script, uncaught errors and blank pages).
Exit status: 0 pass, 1 check failed, 2 usage error or Chromium missing.
"""
import argparse
import concurrent.futures
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import zlib

CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--enable-logging=stderr", "--v=0", "--hide-scrollbars",
    "--run-all-compositor-stages-before-draw", "--virtual-time-budget=10000",
    "--window-size=1280,2000",
]
CHROMIUM_TIMEOUT_S = 120  # a cold start on a loaded 2-core machine takes ~10 s; generous margin
MIN_NON_WHITE_FRACTION = 0.01   # the brief's threshold: a page of text alone exceeds it only a bit
MIN_DISTINCT_COLOURS = 16       # antialiased curves in several colours give hundreds
# First two palette colours of html_report.cc (tab10 blue and orange): the first two series of
# each chart; the page chrome uses neither. Tolerance per channel: the exact colour is drawn at
# the centre of a 1.6 px line, antialiasing only lightens the edges.
INK_COLOURS = {"#1f77b4": (0x1F, 0x77, 0xB4), "#ff7f0e": (0xFF, 0x7F, 0x0E)}
INK_TOLERANCE = 12
MIN_INK_PIXELS = 100  # per colour; a 900 px wide curve alone gives > 1000


def find_chromium(explicit):
    candidates = [explicit] if explicit else [os.environ.get("FRLQ_CHROMIUM"), "/usr/bin/chromium",
                                              shutil.which("chromium"),
                                              shutil.which("chromium-browser")]
    for candidate in candidates:
        if candidate and os.path.isfile(candidate) and os.access(candidate, os.X_OK):
            return candidate
    return None


def decode_png(data):
    """Returns (width, height, channels, rows) for 8-bit RGB/RGBA non-interlaced PNGs."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG file")
    pos, idat, header = 8, [], None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if header is None:
        raise ValueError("PNG without IHDR")
    width, height, depth, colour_type, _, _, interlace = header
    if depth != 8 or colour_type not in (2, 6) or interlace != 0:
        raise ValueError(f"unsupported PNG: depth {depth}, colour type {colour_type}, "
                         f"interlace {interlace}")
    channels = 3 if colour_type == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        kind, line = raw[start], bytearray(raw[start + 1:start + 1 + stride])
        if kind == 1:    # Sub
            for i in range(channels, stride):
                line[i] = (line[i] + line[i - channels]) & 0xFF
        elif kind == 2:  # Up
            line = bytearray((a + b) & 0xFF for a, b in zip(line, previous))
        elif kind == 3:  # Average
            for i in range(stride):
                left = line[i - channels] if i >= channels else 0
                line[i] = (line[i] + ((left + previous[i]) >> 1)) & 0xFF
        elif kind == 4:  # Paeth
            for i in range(stride):
                a = line[i - channels] if i >= channels else 0
                c = previous[i - channels] if i >= channels else 0
                line[i] = (line[i] + paeth_predictor(a, previous[i], c)) & 0xFF
        elif kind != 0:
            raise ValueError(f"bad PNG filter type {kind} in row {y}")
        rows.append(bytes(line))
        previous = line
    return width, height, channels, rows


def paeth_predictor(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else (b if pb <= pc else c)


def encode_png_all_filters(width, height, pixel):
    """Test encoder: RGB PNG whose row y uses filter type y % 5, so decode_png is checked on
    every filter (Chromium's choice of filters is not ours to control)."""
    raw, previous = bytearray(), bytes(3 * width)
    for y in range(height):
        line = bytes(v for x in range(width) for v in pixel(x, y))
        kind = y % 5
        out = bytearray([kind])
        for i, v in enumerate(line):
            a = line[i - 3] if i >= 3 else 0
            b = previous[i]
            c = previous[i - 3] if i >= 3 else 0
            predictor = [0, a, b, (a + b) >> 1, paeth_predictor(a, b, c)][kind]
            out.append((v - predictor) & 0xFF)
        raw += out
        previous = line

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(
            ">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0,
                                                                   0, 0))
            + chunk(b"IDAT", zlib.compress(bytes(raw))) + chunk(b"IEND", b""))


def check_png_decoder():
    """Round trip through all five PNG filter types; returns an error message or None."""
    def pixel(x, y):
        return ((7 * x + 3 * y) % 256, (x * y) % 256, (255 - 11 * x + 5 * y * y) % 256)
    width, height = 23, 15
    w, h, channels, rows = decode_png(encode_png_all_filters(width, height, pixel))
    expected = [bytes(v for x in range(width) for v in pixel(x, y)) for y in range(height)]
    if (w, h, channels) != (width, height, 3) or rows != expected:
        return "decode_png does not reproduce a synthetic image using all five filter types"
    return None


def screenshot_statistics(png_path):
    with open(png_path, "rb") as f:
        width, height, channels, rows = decode_png(f.read())
    non_white, colours = 0, set()
    ink = {name: 0 for name in INK_COLOURS}
    for row in rows:
        for i in range(0, len(row), channels):
            r, g, b = row[i], row[i + 1], row[i + 2]
            if r < 245 or g < 245 or b < 245:
                non_white += 1
                colours.add((r, g, b))
                for name, (R, G, B) in INK_COLOURS.items():
                    if abs(r - R) <= INK_TOLERANCE and abs(g - G) <= INK_TOLERANCE and \
                            abs(b - B) <= INK_TOLERANCE:
                        ink[name] += 1
    return {"width": width, "height": height, "non_white_fraction": non_white / (width * height),
            "distinct_colours": len(colours) + 1, "ink": ink}


def check_page(chromium, page, screenshot_path, expected_texts=()):
    """Returns (failures: dict check -> list of messages, info: dict)."""
    failures = {"dom": [], "console": [], "screenshot": [], "content": []}
    with open(page, encoding="utf-8", errors="replace") as f:
        source = f.read()
    canvases = len(re.findall(r'<canvas class="frlq-chart"', source))
    profile = tempfile.mkdtemp(prefix="frlq_chromium_profile_")
    try:
        started = time.monotonic()
        try:
            run = subprocess.run(
                [chromium, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
                 f"--screenshot={screenshot_path}", "--dump-dom",
                 "file://" + os.path.abspath(page)],
                capture_output=True, text=True, errors="replace", timeout=CHROMIUM_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            failures["dom"].append(f"Chromium did not finish within {CHROMIUM_TIMEOUT_S} s")
            return failures, {"seconds": time.monotonic() - started}
        seconds = time.monotonic() - started
    finally:
        shutil.rmtree(profile, ignore_errors=True)

    body = re.search(r"<body([^>]*)>", run.stdout)
    if run.returncode != 0 or body is None:
        failures["dom"].append(f"Chromium exit status {run.returncode}, no <body> in the dumped "
                               f"DOM; stderr tail: {run.stderr[-600:]}")
    else:
        attributes = dict(re.findall(r'([\w-]+)="([^"]*)"', body.group(1)))
        expected = attributes.get("data-charts-expected")
        rendered = attributes.get("data-charts-rendered")
        errors = attributes.get("data-chart-errors")
        if rendered is None:
            failures["dom"].append("no data-charts-rendered marker: the chart script did not finish")
        elif expected != str(canvases) or rendered != str(canvases):
            failures["dom"].append(f"{rendered} charts rendered, page expects {expected}, file has "
                                   f"{canvases} chart canvases")
        if errors is not None:
            items = re.findall(r"<li>(.*?)</li>", run.stdout)
            failures["dom"].append(f"page reported {errors} JavaScript error(s): {items[:3]}")
    for text in expected_texts:
        if text not in run.stdout:
            failures["content"].append(f"the rendered page does not contain {text!r}")
    for message in re.findall(r':CONSOLE[^\]]*\] "(.*)", source:', run.stderr):
        if "uncaught" in message.lower() or "error" in message.lower():
            failures["console"].append(message)

    info = {"seconds": seconds, "canvases": canvases}
    if not os.path.isfile(screenshot_path):
        failures["screenshot"].append("Chromium wrote no screenshot")
    else:
        stats = screenshot_statistics(screenshot_path)
        info.update(stats)
        if stats["non_white_fraction"] < MIN_NON_WHITE_FRACTION:
            failures["screenshot"].append(
                f"blank: {100 * stats['non_white_fraction']:.2f} % non-white pixels "
                f"(< {100 * MIN_NON_WHITE_FRACTION} %)")
        if stats["distinct_colours"] < MIN_DISTINCT_COLOURS:
            failures["screenshot"].append(f"only {stats['distinct_colours']} distinct colours")
        if canvases > 0:
            # Ink is required of each palette colour the page's chart data names: a report with
            # one design draws no second (orange) series, and must not fail for it.
            named = {name for name in INK_COLOURS if f'"color":"{name}"' in source.lower()}
            for name, count in stats["ink"].items():
                if name in named and count < MIN_INK_PIXELS:
                    failures["screenshot"].append(
                        f"no chart ink: {count} pixels of {name} (< {MIN_INK_PIXELS})")
    return {k: v for k, v in failures.items() if v}, info


def describe(page, failures, info):
    shot = ""
    if "non_white_fraction" in info:
        shot = (f", {100 * info['non_white_fraction']:.1f} % non-white, "
                f"{info['distinct_colours']} colours, ink {info['ink']}")
    verdict = "PASS" if not failures else "FAIL " + "; ".join(
        f"[{check}] " + " | ".join(messages) for check, messages in failures.items())
    return f"{os.path.basename(page)}: {verdict} ({info.get('seconds', 0):.1f} s{shot})"


def check_pages(chromium, pages, screenshot_dir, expectations, expected_texts=()):
    """expectations: page -> None (must pass) or the check name that must fail."""
    os.makedirs(screenshot_dir, exist_ok=True)
    ok = True
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:  # 2-core machine
        futures = {page: pool.submit(check_page, chromium, page, os.path.join(
            screenshot_dir, os.path.splitext(os.path.basename(page))[0] + ".png"),
            expected_texts) for page in pages}
        for page in pages:
            failures, info = futures[page].result()
            print(describe(page, failures, info))
            must_fail = expectations.get(page)
            if must_fail is None and failures:
                ok = False
            elif must_fail is not None and must_fail not in failures:
                print(f"  SELF-TEST FAILURE: {os.path.basename(page)} is broken on purpose but "
                      f"the '{must_fail}' check did not catch it")
                ok = False
            elif must_fail is not None:
                print(f"  (expected: the '{must_fail}' check caught the deliberate breakage)")
    return ok


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pages", nargs="*", help="HTML report files to check")
    parser.add_argument("--chromium", help="Chromium binary (default: /usr/bin/chromium)")
    parser.add_argument("--screenshot-dir", help="where to keep the PNGs (default: temp dir)")
    parser.add_argument("--self-test", action="store_true")
    parser.add_argument("--sample-program", help="with --self-test: writes the sample pages")
    parser.add_argument("--work-dir", help="with --self-test: directory for the sample pages")
    parser.add_argument("--expect-text", action="append", default=[],
                        help="text every page's rendered DOM must contain (repeatable)")
    args = parser.parse_args()

    chromium = find_chromium(args.chromium)
    if chromium is None:
        print("check_report_in_browser: Chromium not found (looked for --chromium, $FRLQ_CHROMIUM, "
              "/usr/bin/chromium, chromium on PATH). Install the Debian package 'chromium' "
              "(scripts/setup.sh --test does). The browser check cannot pass without it "
              "(exit status 2).",
              file=sys.stderr)
        return 2
    started = time.monotonic()
    decoder_error = check_png_decoder()
    if decoder_error:
        print(f"check_report_in_browser: {decoder_error}", file=sys.stderr)
        return 1
    expectations = {}
    pages = list(args.pages)
    if args.self_test:
        if not args.sample_program or not args.work_dir:
            parser.error("--self-test needs --sample-program and --work-dir")
        shutil.rmtree(args.work_dir, ignore_errors=True)
        subprocess.run([args.sample_program, args.work_dir], check=True)
        broken = {"no_chart_js.html": "dom", "chart_throws.html": "dom",
                  "uncaught_error.html": "console", "blank_page.html": "screenshot"}
        pages = [os.path.join(args.work_dir, "good.html"),
                 os.path.join(args.work_dir, "one_series.html")] + \
            [os.path.join(args.work_dir, name) for name in broken]
        expectations = {os.path.join(args.work_dir, name): check for name, check in broken.items()}
    if not pages:
        parser.error("no pages given")
    for page in pages:
        if not os.path.isfile(page):
            print(f"check_report_in_browser: no such file {page}", file=sys.stderr)
            return 2
    screenshot_dir = args.screenshot_dir or (
        os.path.join(args.work_dir, "screenshots") if args.work_dir
        else tempfile.mkdtemp(prefix="frlq_report_screenshots_"))
    ok = check_pages(chromium, pages, screenshot_dir, expectations, args.expect_text)
    print(f"check_report_in_browser: {'OK' if ok else 'FAILED'} ({len(pages)} pages, "
          f"{time.monotonic() - started:.1f} s; screenshots in {screenshot_dir})")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
