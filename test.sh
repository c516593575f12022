#!/usr/bin/env bash
# Every test: the Rust workspace's, then the Python package's (built by maturin and installed
# into a virtual environment, .venv, with what its tests need: gymnasium, numpy, pytest, Ray
# for the sweep tests, and the official MCAP readers: Python's `mcap` with jsonschema, and
# npm's @mcap/core, which Foxglove uses, installed into .node; and CommonRoad's vehicle models, the
# reference the drift model is checked against). `.ci/run` calls exactly this.
set -euo pipefail
cd "$(dirname "$0")"

cargo test --workspace

python=${PYTHON:-python3}
[[ -x .venv/bin/python ]] || "$python" -m venv .venv
.venv/bin/python -m pip install -q 'maturin>=1.16,<2' 'gymnasium>=1.0' numpy pytest 'ray>=2.9' \
    'mcap>=1.2,<2' 'mcap-protobuf-support>=0.5,<1' 'jsonschema>=4.18,<5' \
    'commonroad-vehicle-models==3.0.2'
if command -v npm >/dev/null && [[ ! -d .node/node_modules/@mcap/support ]]; then
    npm install --prefix .node --no-audit --no-fund --silent '@mcap/core@^2' '@mcap/support@^1'
fi
export CARSIM_NODE_MODULES="$PWD/.node/node_modules"
# maturin builds the extension in release mode into the workspace's target directory.
PATH="$PWD/.venv/bin:$PATH" .venv/bin/python -m pip install -q --no-build-isolation ./crates/carsim-py
RAY_USAGE_STATS_ENABLED=0 .venv/bin/python -m pytest -q crates/carsim-py/tests
