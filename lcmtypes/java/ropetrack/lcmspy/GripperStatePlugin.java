// lcm-spy plugin for ropetrack.gripper_state_t: the robot's grippers in a rotatable 3D view (green,
// filled when closed, with their ids) and their frame (docs/design.md, "Grippers").
package ropetrack.lcmspy;

import javax.swing.Action;
import javax.swing.JDesktopPane;

import lcm.spy.ChannelData;
import lcm.spy.SpyPlugin;
import ropetrack.gripper_state_t;

public class GripperStatePlugin implements SpyPlugin {
  public GripperStatePlugin() {}

  @Override public boolean canHandle(long fingerprint) { return fingerprint == gripper_state_t.LCM_FINGERPRINT; }

  @Override public Action getAction(JDesktopPane desktop, ChannelData channel) {
    return new ViewerAction("ropetrack: grippers, 3D view", "grippers", desktop, channel);
  }
}
