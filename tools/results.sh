#!/usr/bin/env bash
# The README's "Results in the simulator", made again: the four sweeps of the
# bench x operator ablation into one new store, then every table `report`
# prints of them into docs/results/ (the files the README quotes, which
# tests/app/readme_results_test.cpp checks it quotes exactly).
#   tools/results.sh STORE.db [BINARY]   record and run the sweeps (about 30 min on 2 cores)
#   tools/results.sh --tables STORE.db [BINARY]   only write the tables of a store made so
set -euo pipefail
cd "$(dirname "$0")/.."
tables_only=0
if [ "${1:-}" = "--tables" ]; then tables_only=1; shift; fi
db=${1:?"usage: tools/results.sh [--tables] STORE.db [BINARY]"}
bin=${2:-build/bcstation}
out=docs/results
if ((!tables_only)); then
  [ -e "$db" ] && { echo "results: $db exists; give a new store" >&2; exit 2; }
  "$bin" experiment --sim --db "$db" --quiet                                          # 1
  "$bin" experiment --sim --db "$db" --quiet --bench randomised                       # 2
  "$bin" experiment --sim --db "$db" --quiet --operator scripted                      # 3
  "$bin" experiment --sim --db "$db" --quiet --bench randomised --operator scripted   # 4
fi
mkdir -p "$out"
for t in table1 wilson paper seeds reasons rule behaviour generalisation; do
  "$bin" report --db "$db" --experiment 1 --table "$t" -o "$out/default-$t.txt" --force >/dev/null
done
for e in 2 3 4; do
  "$bin" report --db "$db" --experiment "$e" --table paper -o "$out/sweep$e-paper.txt" --force >/dev/null
  "$bin" report --db "$db" --experiment "$e" --table reasons -o "$out/sweep$e-reasons.txt" --force >/dev/null
done
"$bin" report --db "$db" --table ablation -o "$out/ablation.txt" --force >/dev/null
for f in mse success behaviour curves; do
  paper=(); case $f in mse|success) paper=(--paper) ;; esac
  "$bin" report --db "$db" --experiment 1 --figure "$f" "${paper[@]}" --format png \
    -o "$out/default-$f.png" --force >/dev/null
done
"$bin" report --db "$db" --experiment 1 --card -o "$out/default-card.md" --force >/dev/null
echo "results: wrote $out/ from $db"
