// lcm-spy plugin for ropetrack.point_cloud_t: the points in a rotatable 3D view (observed cyan,
// recovered yellow) with their counts.
package ropetrack.lcmspy;

import javax.swing.Action;
import javax.swing.JDesktopPane;

import lcm.spy.ChannelData;
import lcm.spy.SpyPlugin;
import ropetrack.point_cloud_t;

public class PointCloudPlugin implements SpyPlugin {
  public PointCloudPlugin() {}

  @Override public boolean canHandle(long fingerprint) { return fingerprint == point_cloud_t.LCM_FINGERPRINT; }

  @Override public Action getAction(JDesktopPane desktop, ChannelData channel) {
    return new ViewerAction("ropetrack: point cloud, 3D view", "point cloud", desktop, channel);
  }
}
