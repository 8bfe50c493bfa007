# Sourced by .ci/run: the headless browser of the studio's end-to-end tests
# (plugins/studio/tests/e2e). Debian's chromium, never `playwright install` (it downloads a
# browser from a CDN); Playwright is pinned in requirements-dev.txt and launches /usr/bin/chromium.
if [ ! -x /usr/bin/chromium ]; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q chromium chromium-driver fonts-dejavu-core
fi
/usr/bin/chromium --version 2>/dev/null | head -1
.venv/bin/python -c "import importlib.metadata as m; print('playwright', m.version('playwright'))"
