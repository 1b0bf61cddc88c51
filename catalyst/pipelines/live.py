# script-version: 2.0
# demvof's Catalyst Live link: publishes every channel to a ParaView GUI that has
# Catalyst > Connect open (demvof run CASE --live HOST:PORT). It renders nothing here;
# ParaView pulls the data it shows, and its Pause button stops the run.
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import demvof_pipeline as dp
from paraview.simple import *

channels = [dp.producer(n) for n in ("fluid", "particles", "vessel", "impeller", "history")]

from paraview import catalyst
options = catalyst.Options()
options.GlobalTrigger = "TimeStep"
options.EnableCatalystLive = 1
options.CatalystLiveTrigger = "TimeStep"
options.CatalystLiveURL = dp.SETTINGS["live_url"] or "127.0.0.1:22222"
