"""A ParaView client on Catalyst Live, as ParaView's Catalyst > Connect is: it listens,
a `demvof run CASE --live localhost:PORT` connects, and the client pulls the fluid grid
and the particles, pauses the run, and lets it go on.

Usage: pvpython live_client.py PORT RESULT_JSON PID_FILE [TIMEOUT_S]

Prints "listening" once the port is open. PID_FILE is where the test writes the
simulation's process id; the client reads the simulation's CPU time from /proc while
the run is paused. RESULT_JSON gets what the client saw.
"""
import json
import os
import sys
import time

from paraview.simple import *
from paraview import live

port, result_path, pid_file = int(sys.argv[1]), sys.argv[2], sys.argv[3]
timeout = float(sys.argv[4]) if len(sys.argv) > 4 else 300.0

seen = {"connected": False, "updates": 0, "closed": False}


def on_created(link, event):
    seen["connected"] = True
    for name in ("fluid", "particles"):
        live.ExtractCatalystData(link, name)


def on_update(link, event):
    seen["updates"] += 1


def on_closed(link, event):
    seen["closed"] = True


link = live.ConnectToCatalyst("127.0.0.1", port)
link.AddObserver("ConnectionCreatedEvent", on_created)
link.AddObserver("UpdateEvent", on_update)
link.AddObserver("ConnectionClosedEvent", on_closed)
print("listening", flush=True)


def cpu_seconds(pid):
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def pump(seconds, until=None):
    end = time.time() + seconds
    while time.time() < end and not seen["closed"]:
        live.ProcessServerNotifications()
        if until is not None and until():
            return True
        time.sleep(0.02)
    return False


def describe(name):
    src = FindSource(name)
    if src is None:
        return None
    src.UpdatePipeline()
    info = src.GetDataInformation()
    out = {"cells": info.GetNumberOfCells(), "points": info.GetNumberOfPoints(),
           "cell_arrays": sorted(src.CellData.keys()), "point_arrays": sorted(src.PointData.keys())}
    t = src.FieldData.GetArray("time")
    if t is not None:
        out["time"] = t.GetRange()[0]
    return out


result = {"ok": False}
start = time.time()
# 1. the run connects and sends data
pump(timeout, until=lambda: seen["connected"] and seen["updates"] >= 1 and FindSource("fluid") is not None)
pump(0.5)
result["first"] = {"fluid": describe("fluid"), "particles": describe("particles")}
# 2. pause: the run stops at its next Catalyst execution and waits there
def data_time():
    d = describe("fluid")
    return d.get("time", -1.0) if d else -1.0


if seen["connected"] and not seen["closed"]:
    t_first = data_time()
    live.PauseCatalyst(link, True)
    pump(120, until=lambda: data_time() > t_first)  # the run has reached it and waits
    pid = int(open(pid_file).read())
    c0 = cpu_seconds(pid)
    pump(3.0)
    result["paused_cpu_s"] = cpu_seconds(pid) - c0
    result["paused_wall_s"] = 3.0
    result["paused_at"] = describe("fluid")
    t_paused = data_time()
    live.PauseCatalyst(link, False)
    # 3. it goes on: later data arrive
    pump(120, until=lambda: data_time() > t_paused)
    result["resumed"] = describe("fluid")
    pump(timeout - (time.time() - start))
result.update(seen)
result["ok"] = True
json.dump(result, open(result_path, "w"), indent=1)
print(json.dumps(result, indent=1))
