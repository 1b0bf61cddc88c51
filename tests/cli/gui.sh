#!/usr/bin/env bash
# demvof-gui, headless: a valid case shows "valid", a broken one shows the file:line:key
# message; each writes a non-blank screenshot.  Usage: gui.sh DEMVOF_GUI SOURCE_DIR OUT_DIR
set -u
gui=$1; src=$2; out=$3
mkdir -p "$out"
export QT_QPA_PLATFORM=offscreen
"$gui" "$src/cases/demo.toml" --screenshot "$out/gui-valid.png" > "$out/valid.txt" 2>/dev/null; rc=$?
[[ $rc -eq 0 ]] && grep -q "valid: 32 x 32 x 42 cells" "$out/valid.txt" || { echo "FAIL: valid case: exit $rc, $(cat "$out/valid.txt")"; exit 1; }
sed 's/^count = 3000/count = 0/' "$src/cases/demo.toml" > "$out/broken.toml"
line=$(grep -n '^count = 0' "$out/broken.toml" | cut -d: -f1)
"$gui" "$out/broken.toml" --screenshot "$out/gui-error.png" > "$out/error.txt" 2>/dev/null; rc=$?
[[ $rc -eq 2 ]] && grep -q "broken.toml:$line: key 'insertion.count': value 0 is out of range" "$out/error.txt" ||
  { echo "FAIL: broken case: exit $rc, $(cat "$out/error.txt")"; exit 1; }
for f in gui-valid.png gui-error.png; do
  size=$(stat -c %s "$out/$f"); (( size > 20000 )) || { echo "FAIL: $f is $size bytes (blank?)"; exit 1; }
done
echo "ok: $(cat "$out/valid.txt"); error shown: $(cat "$out/error.txt")"
