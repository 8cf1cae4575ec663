#!/usr/bin/env bash
# Creates .venv and installs genrob with its test extras. Installs the system libraries that headless
# MuJoCo rendering needs (EGL, with OSMesa as the fallback) when they are missing and we may use apt.
# GENROB_SETUP=demo (what `make demo` uses): genrob and its runtime dependencies only, with pip's progress shown;
# no test extras, Chromium or Ray, which the main job does not need.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-python3}
MODE=${GENROB_SETUP:-test}

need_apt=()
ldconfig -p 2>/dev/null | grep -q 'libEGL.so.1' || need_apt+=(libegl1 libgl1 libgles2)
ldconfig -p 2>/dev/null | grep -q 'libOSMesa' || need_apt+=(libosmesa6)
if ((${#need_apt[@]})) && command -v apt-get >/dev/null && [[ $(id -u) == 0 ]]; then
    echo "setup: installing system packages for headless rendering: ${need_apt[*]}"
    apt-get update -qq >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}" >/dev/null \
        || echo "setup: warning: could not install ${need_apt[*]}; rendering may be unavailable" >&2
fi
[[ $MODE == demo ]] || {
# Headless Chromium: the report test opens report.html in it (the test skips where it is missing).
if ! command -v chromium >/dev/null && ! command -v chromium-browser >/dev/null && command -v apt-get >/dev/null \
        && [[ $(id -u) == 0 ]]; then
    echo "setup: installing chromium (headless check of the experiment report)"
    apt-get update -qq >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null \
        || echo "setup: warning: could not install chromium; the report's browser test will be skipped" >&2
fi
}

[[ -x .venv/bin/python ]] || "$PY" -m venv .venv
if [[ $MODE == demo ]]; then
    echo "setup: installing genrob and its dependencies into .venv (a few minutes on a fresh machine)"
    .venv/bin/pip install --disable-pip-version-check -e .
    echo "setup: done (.venv ready for the demo)"
    exit 0
fi
.venv/bin/pip install -q --disable-pip-version-check -e ".[test]"
# Ray (optional extra): the experiment runner's cluster path, tested on a local instance; its test skips without it.
.venv/bin/pip install -q --disable-pip-version-check -e ".[ray]" || echo "setup: warning: could not install ray" >&2
echo "setup: done (.venv ready)"
