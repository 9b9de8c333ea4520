# The four processing nodes on an ASTERIX input: a file (raw or pcap) or udp://ADDR:PORT.
#   survfuse launch launch_cfg/pipeline.yaml input:=out/smoke/asterix.pcap params:=launch_cfg/params/smoke.yaml
# Each node runs as its own process over DDS (loopback; name interfaces in the parameter
# file to go beyond), or all in one process with --in-process.
launch:
  - arg: {name: input, default: out/smoke/asterix.pcap}
  - arg: {name: params, default: "$(dirname)/params/smoke.yaml"}
  - node:
      pkg: survfuse
      exec: asterix_ingest
      name: asterix_ingest
      param:
        - {from: "$(var params)"}
        - {name: input, value: "$(var input)"}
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
