# shellcheck shell=bash
# The workspace environment, to be sourced (bash or zsh) after ros2_ws/bootstrap has succeeded:
# the virtual environment, the ament prefixes (the venv itself and the colcon install), the
# `ros2` stand-in on PATH, and DDS kept on this machine.
#
# Overrides: MAPLE_BUILD_DIR and MAPLE_VENV, as for ros2_ws/bootstrap.

_maple_ws=$(cd "$(dirname "${BASH_SOURCE[0]:-${(%):-%x}}")" && pwd)
_maple_build_dir=${MAPLE_BUILD_DIR:-$_maple_ws}
_maple_venv=${MAPLE_VENV:-$_maple_ws/.venv}

if [ ! -f "$_maple_venv/.maple-deps-stamp" ] || [ ! -f "$_maple_build_dir/.maple-packages-stamp" ]; then
  echo "env.sh: the workspace is not set up (or its last set-up failed); run ros2_ws/bootstrap" >&2
  unset _maple_ws _maple_build_dir _maple_venv
  return 1 2>/dev/null || exit 1
fi

# shellcheck disable=SC1091
source "$_maple_venv/bin/activate"
export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
# shellcheck disable=SC1091
COLCON_CURRENT_PREFIX="$_maple_build_dir/install" source "$_maple_build_dir/install/local_setup.sh"
export PATH="$_maple_ws/bin:$PATH"
export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
# Every process the project starts keeps DDS on this host: the Fast DDS profile binds every DDS
# socket to 127.0.0.1, and rmw_fastrtps applies it unchanged only with the range SYSTEM_DEFAULT
# (LOCALHOST would add a UDP transport bound to every interface; see maple_design/ros/dds_scope.py).
export FASTRTPS_DEFAULT_PROFILES_FILE="$_maple_ws/fastdds-loopback.xml"
export FASTDDS_DEFAULT_PROFILES_FILE="$_maple_ws/fastdds-loopback.xml"
export ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT
# numpy's AVX-512 float64 kernels (sin, cos, exp, log...) differ from glibc by a few ULP
# (numpy#23523), and an episode turns that into other scores: every process the project
# starts uses the kernels of an AVX2 machine, so that results and tests/maple_sim's golden
# file need not depend on whether the CPU has AVX-512 (not yet checked on such a CPU).
export NPY_DISABLE_CPU_FEATURES="X86_V4 AVX512_ICL AVX512_SPR"
unset _maple_ws _maple_build_dir _maple_venv
