#!/usr/bin/env bash
# Runs `glint view SCENE` in a virtual X display (called through `xvfb-run -a` by
# tests/view.rs): waits for the first complete frame, takes a screenshot of the window with
# xwd, shows the overlay (H) and takes a second one, closes the window with the Escape key and
# prints glint's exit status.
# Usage: view_under_xvfb.sh GLINT SCENE SHOT.xwd OVERLAY.xwd LOG
set -u
glint=$1 scene=$2 shot=$3 overlay=$4 log=$5
"$glint" view "$scene" >"$log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
    grep -q "view complete" "$log" && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
done
if ! grep -q "view complete" "$log"; then
    echo "no complete frame"; cat "$log"; kill "$pid" 2>/dev/null; exit 1
fi
wid=$(xdotool search --name '^glint: ' | head -1)
[ -n "$wid" ] || { echo "no window"; kill "$pid"; exit 1; }
xwd -id "$wid" -silent >"$shot"
# Focus the window (there is no window manager), then C prints the camera line and Escape closes.
xdotool windowfocus "$wid" 2>/dev/null
# Held for a moment: the window reads the keyboard once a frame.
press() { xdotool keydown --window "$wid" "$1"; sleep 0.3; xdotool keyup --window "$wid" "$1" 2>/dev/null; }
press h
sleep 0.5
xwd -id "$wid" -silent >"$overlay"
press h
press c
for _ in $(seq 1 50); do grep -q "^camera " "$log" && break; sleep 0.1; done
# An edit with an error keeps the last image; a good edit reloads.
cp "$scene" "$scene.orig"
sleep 1.1  # a new modification time, even on coarse clocks
echo "sphere 0 0.5" >>"$scene"
for _ in $(seq 1 50); do grep -q "keeping the last good image" "$log" && break; sleep 0.1; done
sleep 1.1
cp "$scene.orig" "$scene"
echo "sphere 0 0.3 0 0.2" >>"$scene"
for _ in $(seq 1 50); do grep -q "^reloaded " "$log" && break; sleep 0.1; done
press Escape
for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$pid" 2>/dev/null; then echo "still open after Escape"; kill "$pid"; exit 1; fi
wait "$pid"
echo "exit $?"
