#!/usr/bin/env bash
# Installs sharc's build and run dependencies from Debian 12's archive. Idempotent: packages already
# present are skipped by apt. Run as root (or with sudo).
set -euo pipefail

# Required: the core, the CLI, learning, the simulator, plots, tests, benchmarks and the Python package.
core_pkgs=(
  build-essential cmake pkg-config
  libeigen3-dev            # core linear algebra (fixed-size, allocation-free)
  libyaml-cpp-dev          # the one configuration format
  nlohmann-json3-dev       # model files, summary.json
  libcli11-dev             # the sharc command line
  libmujoco-dev            # the simulated iiwa
  gnuplot-nox              # PNG figures of the case study
  libgtest-dev libgmock-dev
  libbenchmark-dev
  valgrind                 # instruction counts of update() that a loaded machine does not move (scripts/bench_instructions.py)
  emscripten               # the browser page: the core compiled to WebAssembly (web/, scripts/build_web.sh)
  chromium                 # the browser page's test, headless (web/test/browser_test.mjs)
  # The Python package (docs/PYTHON.md), for Debian's /usr/bin/python3: the bindings, arrays, its tests.
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest
  python3-venv python3-setuptools python3-wheel   # the offline `pip install --no-build-isolation` into a venv (its test)
)
# Optional: OpenCV's ANN_MLP as a benchmark reference, ROS 1 for the adapters, libFuzzer, matplotlib, sharc.study.
extra_pkgs=(
  libopencv-ml-dev
  ros-core-dev libroscpp-dev catkin libgeometry-msgs-dev libvisualization-msgs-dev
  libstd-srvs-dev librosbag-dev python3-roslaunch rosout python3-rosnode python3-rostopic
  python3-rospy python3-std-msgs python3-geometry-msgs python3-std-srvs python3-visualization-msgs  # ROS test
  # sharc_node's live parameters: the generator script and message headers (libdynamic-...-dev), and
  # dynparam, which sets them (there is no rqt in Debian 12); the ROS test calls dynparam
  libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  clang libfuzzer-14-dev libclang-rt-14-dev
  clang-tidy-14            # the function-size check (scripts/check_function_size.sh, ctest -L lint)
  python3-matplotlib       # the figure of examples/python/quickstart.py (it prints a table without); sharc.study's figures
  # sharc.study (docs/TUNING.md): population sweeps on a dask.distributed cluster (python3-dask brings
  # python3-yaml, which reads the base configuration), multi-objective tuning with Optuna (its SQLite
  # storage through SQLAlchemy), the progress bar. Its test (python_study) skips without them.
  python3-distributed python3-dask python3-optuna python3-tqdm
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

# SHARC_SKIP_EXTRAS=1 installs the required packages only (no OpenCV, ROS or clang).
pkgs=("${core_pkgs[@]}")
# Node.js runs emscripten's tools and the page's tests; npm installs the browser test's packages
# (web/package-lock.json) into the build tree. A Node.js installed from elsewhere (with its own npm)
# is used as it is.
command -v node >/dev/null || pkgs+=(nodejs)
command -v npm >/dev/null || pkgs+=(npm)
if [ -z "${SHARC_SKIP_EXTRAS:-}" ]; then pkgs+=("${extra_pkgs[@]}"); fi
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup.sh: all packages present"
  exit 0
fi
echo "setup.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
