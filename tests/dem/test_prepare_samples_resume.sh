#!/usr/bin/env bash
# bench/dem/prepare_samples.sh resumes from the newest part-N folder holding a checkpoint,
# however many parts (and part-N.log files next to them) there are. A stand-in `liquefy`
# records where each run starts and is "interrupted" (exit 1) after writing a checkpoint
# until told to finish; nothing under the source tree is written (SAMPLES points to a
# scratch folder).
#   bash test_prepare_samples_resume.sh PATH/TO/prepare_samples.sh
set -euo pipefail
script=$1
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$scratch/build/src/app" "$scratch/samples"
fake=$scratch/build/src/app/liquefy
cat > "$fake" <<'FAKE'
#!/usr/bin/env bash
# Stand-in for `liquefy dem CASE [--set sample.source=... --set sample.file="F"] --out RUN`.
from=fresh out=
while [ $# -gt 0 ]; do
  case $1 in
    --set) case $2 in sample.file=*) from=${2#sample.file=}; from=${from//\"/} ;; esac; shift ;;
    --out) out=$2; shift ;;
  esac
  shift
done
mkdir -p "$out"
echo "$(basename "$out") from $from" >> "$FAKE_LOG"
[ -n "${FAKE_NO_CHECKPOINT:-}" ] || echo "checkpoint of $(basename "$out")" > "$out/checkpoint.ckpt"
[ -n "${FAKE_FINISH:-}" ] || exit 1
echo sample | gzip > "$out/prepared_sample.txt.gz"
echo '{}' > "$out/run.json"
FAKE
chmod +x "$fake"
export FAKE_LOG=$scratch/starts.log TAGS=015 SAMPLES=$scratch/samples
out=$scratch/out
run() { bash "$script" "$scratch/build" "$out" > /dev/null 2>&1 || true; }

run                            # fresh, interrupted after a checkpoint
run                            # resumes part-0
run                            # resumes part-1: the second resume
FAKE_NO_CHECKPOINT=1 run       # stopped before its first checkpoint: part-3 holds none
FAKE_FINISH=1 run              # resumes part-2 (the newest with a checkpoint) and ships
d=$out/prepare-mu015
expected="part-0 from fresh
part-1 from $d/part-0/checkpoint.ckpt
part-2 from $d/part-1/checkpoint.ckpt
part-3 from $d/part-2/checkpoint.ckpt
part-4 from $d/part-2/checkpoint.ckpt"
if [ "$(cat "$FAKE_LOG")" != "$expected" ]; then
  echo "runs started as:"; cat "$FAKE_LOG"; echo "expected:"; echo "$expected"; exit 1
fi
[ -f "$SAMPLES/mu015.txt.gz" ] || { echo "the finished sample was not shipped"; exit 1; }
ls "$d"/part-*.log > /dev/null  # the logs that confused the old count are there
echo "prepare_samples.sh resumed from the newest checkpoint through 5 parts"
