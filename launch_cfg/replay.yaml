# Replays a bag of raw ASTERIX (/asterix/packets) through the four processing nodes, each its
# own process over DDS (loopback). On a fresh clone this replays the sample bag:
#   survfuse launch launch_cfg/replay.yaml
#   survfuse launch launch_cfg/replay.yaml rate:=1          # the recorded timing (one hour)
#   survfuse launch launch_cfg/replay.yaml bag:=my_bag params:=my_params.yaml results:=out/r.json
launch:
  - arg: {name: bag, default: "$(dirname)/../bags/thesis_packets"}
  - arg: {name: params, default: "$(dirname)/params/thesis.yaml"}
  - arg: {name: rate, default: max}
  - arg: {name: results, default: ""}
  - node:
      pkg: survfuse
      exec: replay
      name: replay
      param:
        - {from: "$(var params)"}
        - {name: bag, value: "$(var bag)"}
        - {name: rate, value: "$(var rate)"}
        - {name: topics, value: [/asterix/packets]}
  - node:
      pkg: survfuse
      exec: asterix_ingest
      name: asterix_ingest
      param:
        - {from: "$(var params)"}
        - {name: input, value: topic}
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
        - {name: results_json, value: "$(var results)"}
