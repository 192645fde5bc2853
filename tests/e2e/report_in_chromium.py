#!/usr/bin/env python3
"""Loads an agronav report.html in headless Chromium and checks that it shows
what it should (issue 19): no console message, no failed resource, no
content-security-policy violation, every picture decoded, every chart drawn,
and at least --min-figures figures.

    report_in_chromium.py REPORT.html [--min-figures N]

The page itself has no script: a copy of it gets a probe script (and the
policy one inline script more), and Chromium's --dump-dom returns what the
probe found. Exit 0: all checks hold; 1: one failed (printed); 77: no Chromium.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

PROBE = """<script>
const agronavProblems = [];
window.addEventListener('error', e => agronavProblems.push('error: ' + (e.message || (e.target && e.target.outerHTML || '').slice(0, 80))), true);
document.addEventListener('securitypolicyviolation', e => agronavProblems.push('policy: ' + e.violatedDirective + ' ' + e.blockedURI));
window.addEventListener('load', () => setTimeout(() => {
  const figures = document.querySelectorAll('figure');
  const images = [...document.images];
  const charts = [...document.querySelectorAll('figure svg')];
  const out = {
    figures: figures.length,
    images: images.length,
    images_decoded: images.filter(i => i.complete && i.naturalWidth > 0).length,
    charts: charts.length,
    charts_drawn: charts.filter(s => s.getBBox().width > 0 && s.querySelectorAll('path,rect,circle,line').length > 2).length,
    captions: [...figures].filter(f => f.querySelector('figcaption') && f.querySelector('figcaption').textContent.trim()).length,
    problems: agronavProblems,
  };
  const pre = document.createElement('pre');
  pre.id = 'agronav-probe';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
}, 100));
</script>"""


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("report")
    parser.add_argument("--min-figures", type=int, default=1)
    args = parser.parse_args()
    browser = chromium()
    if not browser:
        print("SKIP: no chromium on PATH")
        return 77
    html = open(args.report, encoding="utf-8").read()
    failures = []
    if "<script" in html.lower():
        failures.append("the page has a script")
    # The only URL a self-contained page may name is the SVG namespace.
    remote = [u for u in re.findall(r'(?:src|href)\s*=\s*"([^"]*)"', html) if re.match(r"[a-z]+://", u)]
    if remote:
        failures.append("the page refers to remote resources: %s" % remote[:3])
    if "default-src 'none'" not in html:
        failures.append("the page has no content security policy")

    work = tempfile.mkdtemp(prefix="agronav-report-")
    try:
        probe_page = os.path.join(os.path.dirname(os.path.abspath(args.report)), ".probe-" + os.path.basename(args.report))
        probed = html.replace("default-src 'none';", "default-src 'none'; script-src 'unsafe-inline';", 1)
        probed = probed.replace("</body>", PROBE + "</body>", 1)
        with open(probe_page, "w", encoding="utf-8") as f:
            f.write(probed)
        run = subprocess.run(
            [browser, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--user-data-dir=" + work,
             "--enable-logging=stderr", "--v=0", "--virtual-time-budget=5000", "--dump-dom", "file://" + probe_page],
            capture_output=True, text=True, timeout=120)
        os.remove(probe_page)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    console = [l for l in run.stderr.splitlines() if ":CONSOLE" in l]
    if console:
        failures.append("console messages: %s" % console[:5])
    found = re.search(r'<pre id="agronav-probe">(.*?)</pre>', run.stdout, re.S)
    if not found:
        failures.append("the probe did not report (chromium rc %d): %s" % (run.returncode, run.stderr[-500:]))
    else:
        probe = json.loads(found.group(1).replace("&quot;", '"').replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&"))
        print("%s: %s" % (args.report, json.dumps(probe)))
        if probe["problems"]:
            failures.append("problems while loading: %s" % probe["problems"][:5])
        if probe["figures"] < args.min_figures:
            failures.append("%d figures, fewer than %d" % (probe["figures"], args.min_figures))
        if probe["images_decoded"] != probe["images"]:
            failures.append("%d of %d pictures did not decode" % (probe["images"] - probe["images_decoded"], probe["images"]))
        if probe["charts_drawn"] != probe["charts"]:
            failures.append("%d of %d charts are empty" % (probe["charts"] - probe["charts_drawn"], probe["charts"]))
        if probe["captions"] != probe["figures"]:
            failures.append("%d of %d figures have no caption" % (probe["figures"] - probe["captions"], probe["figures"]))
    for f in failures:
        print("FAIL %s: %s" % (args.report, f))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
