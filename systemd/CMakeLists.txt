# systemd units and udev rules (filled by the service issue)
