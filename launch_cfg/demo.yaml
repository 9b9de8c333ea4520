# The demo: the four processing nodes and the system tracker on a simulated feed, plus the
# standard ROS 2 outputs (markers for RViz/Foxglove, NavSatFix, traffic), a recorder (rosbag2
# MCAP) and the Rerun visualization, each its own process over DDS on loopback. `survfuse demo` runs it
# after simulating the scenario; by hand:
#   survfuse simulate --scenario thesis --out out/demo/sim
#   survfuse launch launch_cfg/demo.yaml input:=out/demo/sim/asterix.ast out:=out/demo
# Every node waits until the others have announced themselves and its writers have matched
# their readers (the launcher gives each node the list of its peers), so nothing is sent
# before its subscribers are there.
launch:
  - arg: {name: input, default: out/demo/sim/asterix.ast}
  - arg: {name: truth, default: out/demo/sim/truth.jsonl}
  - arg: {name: sensors, default: out/demo/sim/sensors.json}
  - arg: {name: params, default: "$(dirname)/params/thesis.yaml"}
  - arg: {name: out, default: out/demo}
  - node:
      pkg: survfuse
      exec: recorder
      name: recorder
      param:
        - {from: "$(var params)"}
        - {name: bag, value: "$(var out)/bag"}
        - {name: log_time, value: stamp}
        - {name: end_after, value: [asterix_ingest, track_association, radar_bias_estimator, adsb_latency_corrector, fusion_tracker, standard_outputs]}
  - node:
      pkg: survfuse
      exec: viz
      name: viz
      param:
        - {from: "$(var params)"}
        - {name: rrd, value: "$(var out)/survfuse.rrd"}
        - {name: truth, value: "$(var truth)"}
        - {name: sensors, value: "$(var sensors)"}
        - {name: end_after, value: [asterix_ingest, track_association, radar_bias_estimator, adsb_latency_corrector, fusion_tracker]}
  - node:
      pkg: survfuse
      exec: asterix_ingest
      name: asterix_ingest
      param:
        - {from: "$(var params)"}
        - {name: input, value: "$(var input)"}
        - {name: sensors, value: "$(var sensors)"}
  - node:
      pkg: survfuse
      exec: track_association
      name: track_association
      param:
        - {from: "$(var params)"}
  - node:
      pkg: survfuse
      exec: radar_bias_estimator
      name: radar_bias_estimator
      param:
        - {from: "$(var params)"}
  - node:
      pkg: survfuse
      exec: adsb_latency_corrector
      name: adsb_latency_corrector
      param:
        - {from: "$(var params)"}
        - {name: results_json, value: "$(var out)/results.json"}
  - node:
      pkg: survfuse
      exec: fusion_tracker
      name: fusion_tracker
      param:
        - {from: "$(var params)"}
        - {name: cat062_file, value: "$(var out)/tracks.ast"}
        - {name: results_json, value: "$(var out)/tracks.json"}
  - node:
      pkg: survfuse
      exec: standard_outputs
      name: standard_outputs
      param:
        - {from: "$(var params)"}
