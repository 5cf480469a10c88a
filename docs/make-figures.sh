#!/usr/bin/env bash
# Regenerate every figure of docs/figures/ (PNG) from the models, with the release
# build of bgc: `docs/make-figures.sh` from anywhere. Overlays use `bgc plot`, which
# draws columns of several CSV files on shared axes (one curve per file).
set -euo pipefail
cd "$(dirname "$0")/.."

# BGC=path/to/bgc uses that binary instead of building the release one.
if [[ -z "${BGC:-}" ]]; then
    cargo build --release --quiet -p bgc-cli
    BGC="${CARGO_TARGET_DIR:-target}/release/bgc"
fi
OUT=docs/figures
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
mkdir -p "$OUT"

# Fig. 4.4 / 4.8: heave and pitch of the passive and the R-S semi-active bicycle.
"$BGC" sim models/bicycle_passive.bg --interval 0.01 -o "$TMP/bicycle_passive.csv"
"$BGC" sim models/bicycle.bg --interval 0.01 -o "$TMP/bicycle_rs.csv"
"$BGC" plot "$TMP/bicycle_passive.csv" "$TMP/bicycle_rs.csv" \
    --label passive --label "R-S semi-active" --columns heave,pitch,body_acc \
    --title "Bicycle over two bumps: passive vs R-S semi-active (Fig. 4.4, 4.8)" \
    -o "$OUT/bicycle_passive_vs_rs.png"

# Fig. 4.11 (and Fig. 4.5 with beta = 1): the R-S quarter car's outputs.
"$BGC" sim models/quarter_car_rs.bg --interval 0.005 -o "$TMP/quarter_rs.csv"
"$BGC" sim models/quarter_car_rs.bg --param beta=1 --interval 0.005 -o "$TMP/quarter_passive.csv"
"$BGC" plot "$TMP/quarter_passive.csv" "$TMP/quarter_rs.csv" \
    --label "passive (beta = 1)" --label "R-S (beta = 0.5)" \
    --columns rel_disp,rel_vel \
    --title "R-S quarter car, road sine at 15 rad/s (Fig. 4.5, 4.11)" \
    -o "$OUT/quarter_car_rs_motion.png"
"$BGC" plot "$TMP/quarter_passive.csv" "$TMP/quarter_rs.csv" \
    --label "passive (beta = 1)" --label "R-S (beta = 0.5)" \
    --columns damper_force,a_body \
    --title "R-S quarter car: damping force, absolute acceleration (Fig. 4.11)" \
    -o "$OUT/quarter_car_rs_forces.png"

# Fig. 3.14 / 3.17: transmissibility from the exact linearization (bgc freq).
for model in passive skyhook; do
    files=() labels=()
    for zeta in 0.2 0.5 1.2; do
        "$BGC" freq "models/sdof_$model.bg" --input base --output v_body \
            --from 1 --to 50 --points 300 --param "zeta=$zeta" \
            -o "$TMP/${model}_$zeta.csv" 2>/dev/null
        files+=("$TMP/${model}_$zeta.csv") labels+=(--label "zeta = $zeta")
    done
    "$BGC" plot "${files[@]}" "${labels[@]}" --columns magnitude \
        --title "SDOF $model transmissibility |X_body/X_base| (bgc freq)" \
        -o "$OUT/transmissibility_$model.png"
done

# Fig. 3.20: the on-off skyhook (nonlinear) transmissibility as a steady-state
# amplitude ratio from one parallel sweep, against the passive and skyhook curves at
# zeta = 0.2. 20 s runs: the amplitude is measured over the last 4 s (>= 1 period).
W=$(seq -s, 2 0.5 50)
"$BGC" sweep models/sdof_semiactive.bg --param "w=$W" --t-end 20 \
    -o "$TMP/semiactive_sweep.csv"
# The sweep's column is the steady amplitude of x_body/amplitude: rename it so it
# shares the panel with the frequency responses' magnitude.
sed -e '1s/x_ratio_amplitude/magnitude/' \
    "$TMP/semiactive_sweep.csv" > "$TMP/semiactive.csv"
"$BGC" plot "$TMP/passive_0.2.csv" "$TMP/skyhook_0.2.csv" "$TMP/semiactive.csv" \
    --label "passive (freq)" --label "skyhook (freq)" --label "on-off skyhook (sweep)" \
    --columns magnitude --x w \
    --title "Transmissibility at zeta = 0.2: passive, skyhook, semi-active (Fig. 3.20)" \
    -o "$OUT/transmissibility_semiactive.png"

# Fig. 4.15-4.16: the solenoid-valve damper bicycle.
"$BGC" sim models/bicycle_solenoid.bg --interval 0.01 -o "$TMP/bicycle_solenoid.csv"
"$BGC" plot "$TMP/bicycle_passive.csv" "$TMP/bicycle_solenoid.csv" \
    --label passive --label "solenoid valve damper" \
    --columns heave,pitch \
    --title "Bicycle with solenoid-valve dampers (Fig. 4.15, 4.16)" \
    -o "$OUT/bicycle_solenoid.png"
"$BGC" plot "$TMP/bicycle_passive.csv" "$TMP/bicycle_solenoid.csv" \
    --label passive --label "solenoid valve damper" \
    --columns front_travel,front_damper_force \
    --title "Bicycle with solenoid-valve dampers: front travel and damper force" \
    -o "$OUT/bicycle_solenoid_front.png"
"$BGC" plot "$TMP/bicycle_solenoid.csv" --label "front damper" \
    --columns front_p_comp,front_p_ext \
    --title "Solenoid-valve damper, front: chamber pressures" \
    -o "$OUT/solenoid_damper_front.png"

ls -l "$OUT"
