#!/usr/bin/env bash
# A lab day on the real arm's code path, without the arm (docs/hardware.md,
# "Bring-up checklist"): every step through `--arm rehearsal`, the station's
# own SSC-32U driver talking over a pty to the simulated board on the wall
# clock. CI runs it (tests/app/cli/rehearsal_day_test.cpp).
#   tools/rehearsal_day.sh [BCSTATION] [DIR]
# BCSTATION defaults to build/bcstation, DIR to a fresh temporary folder.
# Prints each step's command and output; exits non-zero at the first failure.
set -euo pipefail
bin=${1:-build/bcstation}
dir=${2:-$(mktemp -d /tmp/bc-rehearsal-day-XXXXXX)}
mkdir -p "$dir"
db=$dir/day.db
cal=$dir/al5d-calibration.json
baud=115200
step() { printf '\n$ %s\n' "$*"; "$@"; }

# 1. The board answers, every servo without a pulse, the tick traffic fits.
step "$bin" hw check --arm rehearsal --baud "$baud"
# 2. Calibration: each servo's first move, its park pulse taken, saved.
calibration_session() {
  for joint in base shoulder elbow wrist wrist_rotate gripper; do
    printf 'joint %s\nstart\npark\n' "$joint"
  done
  printf 'show\nsave\nquit\n'
}
printf '\n$ %s calibrate --arm rehearsal --baud %s --calibration %s < (a session)\n' "$bin" "$baud" "$cal"
calibration_session | "$bin" calibrate --arm rehearsal --baud "$baud" --calibration "$cal"
# 3. The park pose is recorded now.
step "$bin" hw check --arm rehearsal --baud "$baud" --calibration "$cal"
# 4. Demos at 10 Hz on the wall clock, the simulated operator at the pad.
step "$bin" collect --arm rehearsal --baud "$baud" --calibration "$cal" --count 4 --db "$db"
step "$bin" demos list --db "$db"
# 5. A replay of the first demo: calibration, repeatability and the wire.
step "$bin" demos replay 1 --arm rehearsal --baud "$baud" --calibration "$cal" --db "$db"
# 6. Training (short: the day's point is the path, not the policy).
step "$bin" train --db "$db" --rep delta --demos 2 --epochs 5 --min-steps 50 --quiet
# 7. Trials, scored by the simulator's ground truth.
step "$bin" trial --model 1 --arm rehearsal --baud "$baud" --calibration "$cal" --count 2 --db "$db"
step "$bin" trials list --db "$db"
# 8. Exports: the dataset (robomimic HDF5) and the tables.
step "$bin" dataset export --db "$db" --output "$dir/day.hdf5"
step "$bin" report --db "$db" --all --format markdown --output "$dir/report.md"
step "$bin" db check --db "$db"
printf '\nrehearsal day done in %s\n' "$dir"
