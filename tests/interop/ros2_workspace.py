"""Builds survfuse_msgs (ros/survfuse_msgs) with colcon in a ROS 2 installed from Python wheels,
the way a ROS 2 user builds it on a ROS 2 installation, and writes the loopback-only Fast DDS
profile the rclpy tests use.

  ros2_workspace.py REPO WORKSPACE

Run with the venv's python (tests/interop/requirements/ros2.txt). In WORKSPACE it runs

  colcon build --base-paths REPO/ros --cmake-args -DBUILD_TESTING=OFF

with the venv as the underlay (CMAKE_PREFIX_PATH and AMENT_PREFIX_PATH = the venv's prefix,
which is what `source /opt/ros/<distro>/setup.bash` sets up on a ROS 2 installation), and
skips the build when the inputs (the .msg files, the package files, the requirements) are
those of the last successful build. Prints one JSON object: the workspace, whether it built,
the build's seconds, the environment to run rclpy nodes with the generated types.

The wheels' exported CMake targets name the include directories of the machine they were
built on (/opt/python/cpXY-cpXY/..., a manylinux image); they are pointed at this venv's
Python and numpy headers before the build (nothing else in the venv is changed).
"""
import fcntl
import glob
import hashlib
import json
import os
import re
import subprocess
import sys
import sysconfig
import time

LOOPBACK_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS confined to this host: UDPv4 on 127.0.0.1 only (no shared memory, no other
     interface), discovery by unicast to 127.0.0.1, no multicast. -->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>survfuse_loopback_udp</transport_id>
        <type>UDPv4</type>
        <!-- rclpy drains its socket slower than survfuse's nodes send: 4 MiB (the usual
             net.core.rmem_max) instead of the 208 KiB default, or datagrams are dropped -->
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>64</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="survfuse_loopback" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>survfuse_loopback_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <avoid_builtin_multicast>true</avoid_builtin_multicast>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
"""


def fix_wheel_cmake_paths(prefix):
    """Points the wheels' exported include directories at this venv's headers."""
    py_inc = sysconfig.get_paths()["include"]
    try:
        import numpy
        np_inc = numpy.get_include()
    except ImportError:
        np_inc = None
    changed = 0
    for f in glob.glob(os.path.join(prefix, "share", "*", "cmake", "*.cmake")):
        text = open(f).read()
        if "/opt/python/" not in text:
            continue
        out = re.sub(r"/opt/python/cp\d+-cp\d+t?/include/python\d+\.\d+t?", py_inc, text)
        if np_inc:
            out = re.sub(
                r"/opt/python/cp\d+-cp\d+t?/lib/python\d+\.\d+t?/site-packages/numpy/_core/include",
                np_inc, out)
        if out != text:
            open(f, "w").write(out)
            changed += 1
    return changed


def inputs_digest(repo, requirements):
    h = hashlib.sha256()
    files = sorted(glob.glob(os.path.join(repo, "msg", "*.msg")))
    files += sorted(glob.glob(os.path.join(repo, "ros", "survfuse_msgs", "*")))
    files.append(requirements)
    files.append(__file__)
    for f in files:
        h.update(os.path.relpath(f, repo).encode())
        h.update(open(f, "rb").read())
    return h.hexdigest()


def main():
    repo, ws = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    prefix = sys.prefix
    requirements = os.path.join(repo, "tests", "interop", "requirements", "ros2.txt")
    os.makedirs(ws, exist_ok=True)
    # one build at a time (test processes may start side by side)
    lock = open(os.path.join(ws, ".lock"), "w")
    fcntl.flock(lock, fcntl.LOCK_EX)
    install = os.path.join(ws, "install")
    env = dict(os.environ)
    env["PATH"] = os.path.join(prefix, "bin") + os.pathsep + env.get("PATH", "")
    env["CMAKE_PREFIX_PATH"] = prefix
    env["AMENT_PREFIX_PATH"] = prefix
    env["VIRTUAL_ENV"] = prefix
    digest = inputs_digest(repo, requirements)
    stamp = os.path.join(ws, ".survfuse-inputs")
    built, seconds = False, 0.0
    if not (os.path.exists(stamp) and open(stamp).read() == digest
            and os.path.isdir(os.path.join(install, "survfuse_msgs"))):
        fix_wheel_cmake_paths(prefix)
        for d in ("build", "install", "log"):
            subprocess.run(["rm", "-rf", os.path.join(ws, d)], check=True)
        t0 = time.time()
        cmd = [
            os.path.join(prefix, "bin", "colcon"), "build",
            "--base-paths", os.path.join(repo, "ros"),
            "--event-handlers", "console_cohesion+",
            "--cmake-args", "-DBUILD_TESTING=OFF",
            "-DPython3_EXECUTABLE=" + os.path.join(prefix, "bin", "python"),
        ]
        r = subprocess.run(cmd, cwd=ws, env=env, capture_output=True, text=True)
        seconds = time.time() - t0
        log = os.path.join(ws, "colcon-build.log")
        open(log, "w").write(r.stdout + r.stderr)
        if r.returncode != 0:
            tail = (r.stdout + r.stderr)[-6000:]
            sys.exit(f"colcon build failed ({log}):\n{tail}")
        open(stamp, "w").write(digest)
        built = True
    profile = os.path.join(ws, "fastdds_loopback.xml")
    open(profile, "w").write(LOOPBACK_PROFILE)
    pkg = os.path.join(install, "survfuse_msgs")
    pyver = f"python{sys.version_info.major}.{sys.version_info.minor}"
    run_env = {
        "AMENT_PREFIX_PATH": pkg + os.pathsep + prefix,
        "PYTHONPATH": os.path.join(pkg, "lib", pyver, "site-packages"),
        "LD_LIBRARY_PATH": os.pathsep.join([os.path.join(pkg, "lib"), os.path.join(prefix, "lib")]),
        "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp",
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
        "FASTDDS_DEFAULT_PROFILES_FILE": profile,
        "FASTRTPS_DEFAULT_PROFILES_FILE": profile,
    }
    print(json.dumps({"workspace": ws, "built": built, "seconds": round(seconds, 1),
                      "install": install, "env": run_env}))


if __name__ == "__main__":
    main()
