#!/usr/bin/env bash
# Copyright 2026 The planar2dof_sim Authors
# SPDX-License-Identifier: Apache-2.0
#
# Main job: set-up if needed, then the paper's maneuver through the ROS node set (plant,
# trajectory, one PID per joint: nodes of one process, or one process each with
# --separate-processes; the recorder in a process of its own), each process in its own
# process group, recorded to bags/<run-id>/ (bags/latest points at the newest). No `ros2 launch`.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
usage() {
  cat <<USAGE
usage: ./launch.sh [--lockstep|--realtime|--free-running] [--controller pid|none]
                   [--duration S] [--params FILE] [--urdf FILE [--compliance FILE]]
                   [--no-record] [--no-report] [--bag NAME] [--namespace NS]
                   [--separate-processes]
  --lockstep     step when every PID answered the current step (default; deterministic)
  --realtime     lockstep paced by the wall clock (sim time falls behind when the node
                 set is late)
  --free-running step on the wall clock with the newest commands (latency studies)
  --controller C pid: one PID per joint (default); none: start no controller, the plant
                 waits for yours to answer every joint (run it beside, on the same
                 ROS_DOMAIN_ID: e.g. python examples/computed_torque_controller.py)
  --duration S   simulated time [s] (default: run_duration, 10 s)
  --params FILE  ROS parameter file (default: the installed config/params.yaml; with
                 --urdf: one that holds the arm's home pose with PIDs tuned to it, written
                 to the run's log folder by planar2dof_sim.description.arm_parameters)
  --urdf FILE    simulate this serial arm (robot_description_file): one PID per URDF joint
  --compliance FILE  springs and dampers of its joints (compliance_file; default: the
                 documented defaults)
  --no-record    do not start the recorder (and write no report)
  --no-report    record, but do not write the figures and report.md
  --bag NAME     bag directory name under bags/ (default: run_<date>_<time>, then
                 _<NS> with --namespace)
  --namespace NS start every node in namespace /NS (-r __ns:=/NS): topics /NS/joint_states
                 …, sim time on /NS/clock, so node sets of several arms share a domain
  --separate-processes  one process per node (plant, trajectory, each PID), as
                 `ros2 run` starts them; default: those nodes share one process and one
                 executor (`container`), each still its own ROS node; the recorder has a
                 process of its own either way
exit status: 0 the run completed and its bag holds every published message (a report that
  could not be written is a warning); 1 the run failed (a node died or exited non-zero);
  2 bad options or parameters; 3 the bag lacks messages that were published, or cannot be
  read; 130 interrupted (SIGINT, SIGTERM)
USAGE
}
mode=lockstep duration='' params_file='' record=1 report=1 bag_name='' namespace='' separate=0
controller=pid urdf='' compliance=''
while [ $# -gt 0 ]; do
  case "$1" in
    --realtime) mode=realtime ;;
    --free-running) mode=free_running ;;
    --lockstep) mode=lockstep ;;
    --controller)
      controller=${2:?--controller needs pid or none}; shift
      case "$controller" in
        pid|none) ;;
        *) echo "launch.sh: --controller must be pid or none, not '$controller'" >&2; usage >&2; exit 2 ;;
      esac ;;
    --duration) duration=${2:?--duration needs a value}; shift ;;
    --params) params_file=$(realpath "${2:?--params needs a file}"); shift ;;
    --urdf) urdf=$(realpath "${2:?--urdf needs a file}"); shift ;;
    --compliance) compliance=$(realpath "${2:?--compliance needs a file}"); shift ;;
    --no-record) record=0 ;;
    --no-report) report=0 ;;
    --bag) bag_name=${2:?--bag needs a name}; shift ;;
    --namespace) namespace=${2:?--namespace needs a name}; shift ;;
    --separate-processes) separate=1 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "launch.sh: unknown option $1" >&2; usage >&2; exit 2 ;;
  esac
  shift
done
cd "$root"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
# The run's own domain unless the caller chose one (then `ros2 topic echo` there sees it).
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-60}"
./scripts/setup.sh
# shellcheck disable=SC1091
source scripts/env.sh

# arm1, /arm1 and /arm1/ all name the namespace /arm1; a nested one a/b gives a bag name a_b.
namespace=${namespace#/} namespace=${namespace%/}
ns_args=()
[ -n "$namespace" ] && ns_args=(-r "__ns:=/$namespace")
run_id=${bag_name:-run_$(date +%Y%m%d_%H%M%S)${namespace:+_${namespace//\//_}}}
logs="log/runs/$run_id"
mkdir -p "$logs" bags
[ -n "$compliance" ] && [ -z "$urdf" ] && { echo "launch.sh: --compliance needs --urdf" >&2; exit 2; }
if [ -n "$urdf" ] && [ -z "$params_file" ]; then
  params_file="$logs/arm_params.yaml"
  python3 -m planar2dof_sim.description.arm_parameters "$urdf" ${compliance:+--compliance "$compliance"} \
    > "$params_file" || exit 2
fi
[ -n "$params_file" ] || params_file="$root/install/planar2dof_sim/share/planar2dof_sim/config/params.yaml"
common=(--params-file "$params_file" -p "plant.mode:=$mode" -p "wait_for_recorder:=$([ $record = 1 ] && echo true || echo false)")
[ -n "$duration" ] && common+=(-p "run_duration:=$duration")
[ -n "$urdf" ] && common+=(-p "robot_description_file:=$urdf")
[ -n "$compliance" ] && common+=(-p "compliance_file:=$compliance")
# The joints' names, base first (the URDF's, or joint1 … jointN): one PID each.
read -r -a joint_names < <(python3 - "$params_file" "$urdf" "$compliance" <<'PY'
import sys
from planar2dof_sim import assembly, params
path, urdf, compliance = sys.argv[1:]
overrides = {'robot_description_file': urdf, 'compliance_file': compliance} if urdf else {}
try:
    print(' '.join(assembly.joint_names(params.load(path, overrides=overrides))))
except ValueError as error:
    sys.exit(f'launch.sh: {error}')
PY
) && [ ${#joint_names[@]} -gt 0 ] || exit 2
joints=${#joint_names[@]}

exe() {  # ros2 run where a ROS install provides it, else the same installed executable
  if command -v ros2 >/dev/null 2>&1; then echo "ros2 run planar2dof_sim $1"
  else echo "$root/install/planar2dof_sim/lib/planar2dof_sim/$1"; fi
}
# Every node stops by itself once this shell is gone, even SIGKILLed (node_main.watch_launcher).
export PLANAR2DOF_SIM_LAUNCHER_PID=$$
declare -A pids=()
: > "$logs/pids"
start() {  # name, executable, args...: own process group, output to the run's log folder
  local name=$1; shift
  : > "$logs/$name.log"  # exists before anyone tails it
  # shellcheck disable=SC2046
  setsid $(exe "$1") "${@:2}" > "$logs/$name.log" 2>&1 &
  pids[$name]=$!
  echo "$name ${pids[$name]}" >> "$logs/pids"  # which PID was which, after the fact
}
stop_group() {  # names...: SIGINT, then up to 8 s to exit; SIGTERM, then SIGKILL what hangs
  local name
  for name in "$@"; do kill -INT -- "-${pids[$name]}" 2>/dev/null || true; done
  for _ in $(seq 80); do
    local alive=0
    for name in "$@"; do kill -0 "${pids[$name]}" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && return 0
    sleep 0.1
  done
  for name in "$@"; do
    if kill -0 "${pids[$name]}" 2>/dev/null; then
      echo "launch.sh: $name ignored SIGINT; sending SIGTERM, then SIGKILL" >&2
      kill -TERM -- "-${pids[$name]}" 2>/dev/null || true
      sleep 2
      kill -KILL -- "-${pids[$name]}" 2>/dev/null || true
    fi
  done
}
stop_all() {
  # The recorder last: a node waits at exit until its subscribers have what it sent, and a
  # sample the transport dropped comes again only then, to a recorder still recording.
  local name others=()
  for name in "${!pids[@]}"; do [ "$name" = recorder ] || others+=("$name"); done
  [ ${#others[@]} -gt 0 ] && stop_group "${others[@]}"
  [ -n "${pids[recorder]:-}" ] && stop_group recorder
  return 0
}
reap() {  # wait for every node still listed; report each non-zero exit status
  local name rc
  for name in "${!pids[@]}"; do
    rc=0
    wait "${pids[$name]}" || rc=$?
    [ $rc = 0 ] || { echo "launch.sh: $name exited with status $rc" >&2; status=1; }
  done
}
trap 'stop_all; reap; exit 130' INT TERM

if [ $record = 1 ]; then
  bag="bags/$run_id"
  [ -e "$bag" ] && { echo "launch.sh: $bag exists; choose another --bag" >&2; exit 2; }
  names_list=$(IFS=,; echo "${joint_names[*]}")
  start recorder recorder --ros-args "${ns_args[@]}" -p "bag_path:=$root/$bag" -p "joint_names:=[$names_list]"
  for _ in $(seq 300); do
    grep -q 'recorder ready:' "$logs/recorder.log" 2>/dev/null && break
    kill -0 "${pids[recorder]}" 2>/dev/null || break
    sleep 0.05
  done
  grep -q 'recorder ready:' "$logs/recorder.log" || { cat "$logs/recorder.log" >&2; stop_all; exit 1; }
fi
# --controller none starts no PID: the user's node answers for every joint in their place,
# and the plant (plant.wait_for_controllers) waits for it.
pid_joints='' controllers_text="$joints PID(s)" controller_nodes=1
[ "$controller" = pid ] && pid_joints=$(seq "$joints") && controller_nodes=$joints
[ "$controller" = none ] && controllers_text="no controller (the plant waits for yours on ROS_DOMAIN_ID $ROS_DOMAIN_ID)"
plant_args=(-p "plant.wait_for_controllers:=$controller_nodes")
if [ $separate = 1 ]; then
  start trajectory trajectory --ros-args "${ns_args[@]}" "${common[@]}"
  for j in $pid_joints; do
    start "pid_joint$j" pid --ros-args "${ns_args[@]}" -r "__node:=pid_joint$j" -p "joint_name:=${joint_names[$((j - 1))]}" "${common[@]}"
  done
  start plant plant --ros-args "${ns_args[@]}" "${common[@]}" "${plant_args[@]}"
  main=plant layout='one process per node'
else
  members=(--plant --trajectory) names=(plant trajectory)
  for j in $pid_joints; do
    members+=(--pid "pid_joint$j=${joint_names[$((j - 1))]}") names+=("pid_joint$j")
  done
  start node_set container "${members[@]}" --ros-args "${ns_args[@]}" "${common[@]}" "${plant_args[@]}"
  # One process, one log: each node's name leads its lines there; NODE.log links to it.
  for name in "${names[@]}"; do
    ln -sfn node_set.log "$logs/$name.log"
    echo "$name ${pids[node_set]}" >> "$logs/pids"
  done
  main=node_set layout='plant, trajectory and PIDs in one process'
fi
echo "launch.sh: $mode run '$run_id' in namespace /$namespace: plant, trajectory, $controllers_text$([ $record = 1 ] && echo ', recorder') ($layout); logs in $logs/"

# tail ends with this shell (killed below, or SIGKILLed): --pid $$ rather than the plant's,
# which its parent (this shell, or once it is gone the system's init) may reap only later;
# -s 0.2: it looks every 0.2 s, not every 1 s.
tail -n +1 -f -s 0.2 "$logs/plant.log" --pid $$ | grep --line-buffered -E 'plant: (t =|run complete|node set)|ERROR|WARN' &
tail_pid=$!
status=0
while kill -0 "${pids[$main]}" 2>/dev/null; do
  for name in "${!pids[@]}"; do
    if ! kill -0 "${pids[$name]}" 2>/dev/null && [ "$name" != "$main" ]; then
      echo "launch.sh: $name died during the run (see $logs/$name.log):" >&2
      tail -n 3 "$logs/$name.log" >&2
      status=1
    fi
  done
  [ $status = 0 ] || break
  sleep 0.2
done
if [ $status = 0 ]; then
  wait "${pids[$main]}" || status=$?
  unset "pids[$main]"
fi
kill "$tail_pid" 2>/dev/null || true
stop_all
reap
if [ $status != 0 ]; then  # its own words first: a refused parameter names the field
  echo "launch.sh: $main exited with status $status (see $logs/$main.log):" >&2
  grep -v '^\[INFO\]' "$logs/$main.log" | tail -n 3 >&2 || true
fi

if [ $record = 1 ]; then
  ln -sfn "$run_id" bags/latest
  grep -h 'recorded [0-9]' "$logs/recorder.log" | sed 's/^.*\] //' || true
  # run_summary ends with the bag's completeness line; 3: messages missing, 1: unreadable.
  summary_status=0
  $(exe run_summary) "$bag" --params "$params_file" || summary_status=$?
  if [ $summary_status != 0 ] && [ $status = 0 ]; then
    echo "launch.sh: the bag $bag is $([ $summary_status = 3 ] && echo 'short: messages that were published are missing (the bag short line above names them)' || echo 'unreadable')" >&2
    status=3
  fi
  echo "bag: $bag (bags/latest)"
  if [ $report = 1 ]; then
    if $(exe report) "$bag" > "$logs/report.log" 2>&1; then
      grep -h '^report:' "$logs/report.log" >&2 || true
      echo "report: $bag/report.md (figures beside it)"
    else
      # A warning, not a failed run: the bag holds the run. Its last line says why.
      why=$(tail -n 1 "$logs/report.log")
      echo "launch.sh: WARNING: no report written for $bag: ${why:-the report printed nothing} (see $logs/report.log; the run and its bag are unaffected)" >&2
    fi
  fi
fi
exit "$status"
