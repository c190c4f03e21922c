#!/usr/bin/env bash
# Runs LAMMPS (pair granular: hooke + linear_history + rolling sds + twisting marshall) and
# LIGGGHTS 3.8 (hooke/stiffness, tangential_damping on, rolling_friction epsd2) on the very
# packing bench_dem steps (dense 4913 spheres, k_n = 1e7 N/m, e_n = 0.2 -> gamma_n for the
# mean pair, mu_s = 0.5, mu_r = 0.05, dt = 1e-8 s, skin 0.2 mm, six frictionless walls) with
# mpirun -np 1 and 2, and prints particle-steps per second from their "Loop time" lines.
#   bash bench/dem/peers.sh [DATA_DIR] [STEPS]
# DATA_DIR holds dense_4913.txt/.box written by bench_dem (default build/release/bench/dem/data).
set -euo pipefail
data=${1:-build/release/bench/dem/data}
steps=${2:-2000}
[ -f "$data/dense_4913.txt" ] || { echo "run bench_dem first: $data/dense_4913.txt missing" >&2; exit 1; }
work=$(mktemp -d)
trap '[ -n "${KEEP:-}" ] || rm -rf "$work"' EXIT; [ -n "${KEEP:-}" ] && echo "work dir: $work"
read -r xlo ylo zlo xhi yhi zhi < "$data/dense_4913.box"
n=$(grep -vc '^#' "$data/dense_4913.txt")
# Simulation box 2 mm beyond the walls; the walls themselves are fixes.
awk -v n="$n" -v xlo="$xlo" -v ylo="$ylo" -v zlo="$zlo" -v xhi="$xhi" -v yhi="$yhi" -v zhi="$zhi" '
  BEGIN { m = 2e-3; printf "LAMMPS data from liquefy bench_dem\n\n%d atoms\n1 atom types\n%.17g %.17g xlo xhi\n%.17g %.17g ylo yhi\n%.17g %.17g zlo zhi\n\nAtoms # sphere\n\n", n, xlo-m, xhi+m, ylo-m, yhi+m, zlo-m, zhi+m }
  !/^#/ { printf "%d 1 %.17g 2650 %.17g %.17g %.17g\n", ++id, 2*$4, $1, $2, $3 }' "$data/dense_4913.txt" > "$work/dense.data"
# gamma_n = beta sqrt(k_n / m_ij) for the pair of mean radius (the peers take one value).
gamma_n=$(awk '!/^#/ { s += $4; c++ } END { r = s / c; m = 2650 * 4 / 3 * 3.141592653589793 * r^3; l = log(0.2);
  beta = -2 * l / sqrt(l * l + 3.141592653589793^2); printf "%.6g", beta * sqrt(1e7 / (m / 2)) }' "$data/dense_4913.txt")
gamma_t=$(awk -v g="$gamma_n" 'BEGIN { printf "%.6g", 0.2 * g }')

cat > "$work/lammps.in" <<LMP
units si
atom_style sphere
boundary f f f
newton off
comm_modify vel yes
read_data $work/dense.data
neighbor 0.0002 bin
neigh_modify delay 0 every 1 check yes
pair_style granular
pair_coeff * * hooke 1e7 $gamma_n damping mass_velocity tangential linear_history 8e6 0.2 0.5 rolling sds 4e6 0.05 0.05 twisting marshall
fix wx all wall/gran granular hooke 1e7 $gamma_n damping mass_velocity tangential linear_nohistory 0.0 0.0 xplane $xlo $xhi
fix wy all wall/gran granular hooke 1e7 $gamma_n damping mass_velocity tangential linear_nohistory 0.0 0.0 yplane $ylo $yhi
fix wz all wall/gran granular hooke 1e7 $gamma_n damping mass_velocity tangential linear_nohistory 0.0 0.0 zplane $zlo $zhi
fix integrate all nve/sphere
timestep 1e-8
thermo 1000
run 100
run $steps
LMP

cat > "$work/liggghts.in" <<LIG
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
read_data $work/dense.data
neighbor 0.0002 bin
neigh_modify delay 0
fix m1 all property/global kn peratomtypepair 1 1e7
fix m2 all property/global kt peratomtypepair 1 8e6
fix m3 all property/global gamman peratomtypepair 1 $gamma_n
fix m4 all property/global gammat peratomtypepair 1 $gamma_t
fix m5 all property/global coefficientFriction peratomtypepair 1 0.5
fix m6 all property/global coefficientRollingFriction peratomtypepair 1 0.05
pair_style gran model hooke/stiffness tangential history rolling_friction epsd2 tangential_damping on
pair_coeff * *
fix xw1 all wall/gran model hooke/stiffness tangential no_history primitive type 1 xplane $xlo
fix xw2 all wall/gran model hooke/stiffness tangential no_history primitive type 1 xplane $xhi
fix yw1 all wall/gran model hooke/stiffness tangential no_history primitive type 1 yplane $ylo
fix yw2 all wall/gran model hooke/stiffness tangential no_history primitive type 1 yplane $yhi
fix zw1 all wall/gran model hooke/stiffness tangential no_history primitive type 1 zplane $zlo
fix zw2 all wall/gran model hooke/stiffness tangential no_history primitive type 1 zplane $zhi
fix integrate all nve/sphere
timestep 1e-8
thermo 1000
run 100
run $steps
LIG

rate() {  # last "Loop time of T on P procs for S steps with N atoms" -> N*S/T
  grep "Loop time" "$1" | tail -1 | sed -E 's/.*Loop time of ([0-9.eE+-]+) on [0-9]+ procs for ([0-9]+) steps with ([0-9]+) atoms.*/\1 \2 \3/' |
    awk '{ printf "%.3g", $3 * $2 / $1 }'
}
for code in lammps liggghts; do
  exe=$([ $code = lammps ] && echo lmp || echo liggghts)
  command -v "$exe" >/dev/null || { echo "$code: $exe not installed (apt-get install -y lammps liggghts)"; continue; }
  for np in 1 2; do
    log="$work/$code.$np.log"
    if mpirun --allow-run-as-root --oversubscribe -np "$np" "$exe" -in "$work/$code.in" -log none > "$log" 2>&1; then
      echo "$code np=$np: $(rate "$log") particle-steps/s ($steps steps, $n particles)"
    else
      echo "$code np=$np: failed; last lines:"; tail -5 "$log"
    fi
  done
done
