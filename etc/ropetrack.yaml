# /etc/ropetrack/ropetrack.yaml: the configuration of ropetrackd.service.
# Keys left out keep their defaults. Every key, with its default, range and meaning:
#   ropetrack config --defaults
# Check a file before restarting the service:
#   ropetrackd --config /etc/ropetrack/ropetrack.yaml --check-config
# Unknown keys and out-of-range values are refused at start with a message naming the key.
daemon:
  # The camera: "openni" is the first OpenNI2 device; "openni:SERIAL" picks one. A Kinect v1:
  # "freenect" (libfreenect), "freenect:SERIAL" picks one.
  source: "openni"
  # Empty: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0 (this host only).
  # Use ttl=1 to reach other machines on the LAN (and allow their subnet in the unit, see README).
  lcm_url: ""
  # One prefix per camera: PREFIX_ROPE_STATE, PREFIX_CLOUD, PREFIX_STATUS, PREFIX_FRAME.
  channel_prefix: "ROPETRACK"
  # Raw frames on PREFIX_FRAME (about 1.5 MB each at 640x480, 45 MB/s at 30 Hz): only for
  # recording a session with lcm-logger.
  publish_frames: false
  publish_cloud: true
  status_period: 1.0
  log_level: "info"
  # Recording by the daemon itself: everything it publishes (with publish_frames, the raw frames
  # too, replayable with `ropetrack play --source lcmlog:FILE`) goes to
  # RECORD_DIR/ropetrack-<UTC time>.lcmlog, a new file before one exceeds record_max_mb. Empty: off.
  # An absolute path of an existing directory; under the systemd units (ProtectSystem=strict) the
  # writable one is their StateDirectory:  record_dir: "/var/lib/ropetrack".
  # A full disk is logged once, counted in STATUS= and retried; tracking and publishing go on.
  record_dir: ""
  record_max_mb: 1024

# The tracker (sections rope, perception, registration, simulation, controller, tracking) keeps
# its defaults; for example a rope of known length (0: estimated) and another thickness:
# rope:
#   length: 1.0
#   radius: 0.005
