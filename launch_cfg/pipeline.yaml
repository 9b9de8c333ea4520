# The four processing nodes and the system tracker on an ASTERIX input: a file (raw or pcap)
# or udp://ADDR:PORT.
#   survfuse launch launch_cfg/pipeline.yaml input:=out/smoke/asterix.pcap params:=launch_cfg/params/smoke.yaml
# cat062_port:=N also sends the system tracks as ASTERIX CAT062 to cat062_host (default
# 127.0.0.1) port N.
# Each node runs as its own process over DDS (loopback; name interfaces in the parameter
# file to go beyond), or all in one process with --in-process.
launch:
  - arg: {name: input, default: out/smoke/asterix.pcap}
  - arg: {name: params, default: "$(dirname)/params/smoke.yaml"}
  - arg: {name: cat062_host, default: 127.0.0.1}
  - arg: {name: cat062_port, default: "0"}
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
  - node:
      pkg: survfuse
      exec: fusion_tracker
      name: fusion_tracker
      param:
        - {from: "$(var params)"}
        - {name: cat062_host, value: "$(var cat062_host)"}
        - {name: cat062_port, value: "$(var cat062_port)"}
