#!/bin/sh
# A single-node Slurm on this machine (munged, slurmctld and slurmd as root, in a folder of their own,
# on ports of their own), a 4-task array over a 40-line library through samples/slurm/submit.sh,
# then: the merged report lists every line exactly once, each ok, and each line's files exist.
#   slurm_test.sh PERSONA SUBMIT_SH DIR
set -u
persona="$1"; submit="$2"; dir="$3"
rm -rf "$dir" && mkdir -p "$dir/state" "$dir/spool" "$dir/lib" || exit 1
if [ "$(id -u)" -ne 0 ]; then echo "the single-node Slurm runs its daemons as root"; exit 1; fi
for tool in munged slurmctld slurmd sbatch flite; do
  command -v "$tool" > /dev/null || { echo "$tool is missing (scripts/packages.txt: slurm-wlm, munge, flite)"; exit 1; }
done
host="$(hostname -s)"
port=$((20000 + $$ % 20000))
cleanup() {
  for p in slurmd slurmctld munged; do [ -f "$dir/$p.pid" ] && kill "$(cat "$dir/$p.pid")" 2> /dev/null; done
}
trap cleanup EXIT
dd if=/dev/urandom of="$dir/munge.key" bs=1024 count=1 2> /dev/null && chmod 0400 "$dir/munge.key"
/usr/sbin/munged --force --socket="$dir/munge.sock" --key-file="$dir/munge.key" --log-file="$dir/munged.log" \
  --pid-file="$dir/munged.pid" --seed-file="$dir/munged.seed" || { echo "munged did not start"; exit 1; }
cat > "$dir/slurm.conf" << CONF
ClusterName=persona-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$dir/munge.sock
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=persona Nodes=$host Default=YES MaxTime=10 State=UP
CONF
export SLURM_CONF="$dir/slurm.conf"
slurmctld -f "$SLURM_CONF" || { cat "$dir/slurmctld.log"; echo "slurmctld did not start"; exit 1; }
slurmd -f "$SLURM_CONF" || { cat "$dir/slurmd.log"; echo "slurmd did not start"; exit 1; }
i=0
until sinfo -h -o %t 2> /dev/null | grep -q idle; do
  i=$((i + 1))
  [ $i -gt 30 ] && { sinfo; tail -20 "$dir/slurmctld.log" "$dir/slurmd.log"; echo "the node never became idle"; exit 1; }
  sleep 1
done

# 40 lines: 20 sentences in two voices.
n=0
for s in "The birch canoe slid on the smooth planks." "Glue the sheet to the dark blue background." \
         "It is easy to tell the depth of a well." "These days a chicken leg is a rare dish." \
         "Rice is often served in round bowls." "The juice of lemons makes fine punch." \
         "The box was thrown beside the parked truck." "The hogs were fed chopped corn and garbage." \
         "Four hours of steady work faced us." "A large size in stockings is hard to sell." \
         "The boy was there when the sun rose." "A rod is used to catch pink salmon." \
         "Kick the ball straight and follow through." "Help the woman get back to her feet." \
         "A pot of tea helps to pass the evening." "Smoky fires lack flame and heat." \
         "The soft cushion broke the man's fall." "The salt breeze came across from the sea." \
         "The girl at the booth sold fifty bonds." "The small pup gnawed a hole in the sock."; do
  for voice in slt kal16; do
    n=$((n + 1))
    flite -voice "$voice" -t "$s" -o "$dir/lib/line$n.wav" || exit 1
    printf 'line%d.wav\t%s\n' "$n" "$s" >> "$dir/lib/lines.tsv"
  done
done

sh "$submit" --wait "$persona" "$dir/lib/lines.tsv" "$dir/out" 4 --cpus-per-task=1; rc=$?
report="$dir/out/report.json"
test -s "$report" || { cat "$dir"/out/slurm-*.log; echo "no merged report"; exit 1; }
test $rc -eq 0 || { cat "$dir"/out/slurm-*.log; echo "the merge job ended with $rc"; exit 1; }
lines=$(grep -c '"line":' "$report")
distinct=$(grep '"line":' "$report" | sort -u | wc -l)
ok=$(grep -c '"status": "ok"' "$report")
test "$lines" -eq 40 && test "$distinct" -eq 40 && test "$ok" -eq 40 \
  || { echo "merged report: $lines lines, $distinct distinct, $ok ok (want 40 each)"; exit 1; }
for k in 1 2 3 4; do test -s "$dir/out/report-$k.json" || { echo "no report from shard $k"; exit 1; }; done
files=$(ls "$dir"/out/line*.alignment.json | wc -l)
test "$files" -eq 40 || { echo "$files alignment files, want 40"; exit 1; }
echo "single-node Slurm: 4 shards, 40 lines, each done once and ok"
