#!/bin/sh
# flexcms run's report of a pipeline whose title, parameters and checks are
# markup: report.md keeps them as text (no link, emphasis or table cell is
# opened by them), report.html holds no script, no event handler and no
# link but to http(s) or a relative target, and shows the text as written.
# Usage: report_escape.sh FLEXCMS PYTHON DATA_DIR
FX=$1
PY=$2
DATA=$3
. "$(dirname "$0")/lib.sh"

cat > "$tmp/p.yaml" <<YAML
title: "[x](javascript:alert(1)) <script>alert(2)</script> *em* | [ok](https://example.org/a)"
parameters:
  note: "<img src=x onerror=alert(3)>|\`code\`"
model:
  mesh: $DATA/studies/seed001/coupler.inp
assemble: {}
checks:
  mass: {value: 0.031024, rtol: 1.0e-12, what: "[y](JavaScript:alert(4)) <b onclick=alert(5)>b</b>"}
YAML
status 0 "$FX" run -q "$tmp/p.yaml" -o "$tmp/rep"
"$PY" - "$tmp/rep" <<'PY' || fails=$((fails + 1))
import html.parser, re, sys
d = sys.argv[1]
md = open(d + "/report.md").read()
page = open(d + "/report.html").read()
bad = []
# markup that is not preceded by a backslash (CommonMark's escape)
for raw in [r"\]\(javascript:", r"\]\(JavaScript:", r"<script>", r"<img", r"<b onclick"]:
    if re.search(r"(?<!\\)" + raw, md):
        bad.append("report.md holds %r unescaped" % raw)

class Check(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.text, self.hrefs, self.tags = [], [], []
    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        for k, v in attrs:
            if k.startswith("on"):
                bad.append("event handler %s on <%s>" % (k, tag))
            if k in ("href", "src"):
                self.hrefs.append(v)
    def handle_data(self, data):
        self.text.append(data)

c = Check()
c.feed(page)
text = "".join(c.text)
for t in ("script", "img", "b"):
    if t in c.tags:
        bad.append("report.html has a <%s> element" % t)
for h in c.hrefs:
    scheme = h.split(":", 1)[0].lower() if ":" in h.split("/", 1)[0] else ""
    if scheme not in ("", "http", "https"):
        bad.append("link to %r" % h)
for want in ["[x](javascript:alert(1)) <script>alert(2)</script> *em* | [ok](https://example.org/a)",
             "<img src=x onerror=alert(3)>|`code`",
             "[y](JavaScript:alert(4)) <b onclick=alert(5)>b</b>"]:
    if want not in text:
        bad.append("text %r not shown as written" % want)
print("\n".join(bad) or "report escaped")
sys.exit(1 if bad else 0)
PY
# A stage command line longer than the 1024 bytes the report kept: the
# mesh 1250 bytes deep, shown whole in the Stages table.
deep=$tmp
for k in 1 2 3 4 5; do deep=$deep/$(printf "d$k%.0s" $(seq 125)); done
mkdir -p "$deep"
cp "$DATA/studies/seed001/coupler.inp" "$deep/"
printf 'title: deep\nmodel:\n  mesh: %s/coupler.inp\nassemble: {}\n' "$deep" > "$tmp/deep.yaml"
status 0 "$FX" run -q "$tmp/deep.yaml" -o "$tmp/deep"
expect_in "$tmp/deep/report.md" "| assemble | ran | \`flexcms assemble $deep/coupler.inp" \
    "the whole stage command in the report"
finish report_escape
