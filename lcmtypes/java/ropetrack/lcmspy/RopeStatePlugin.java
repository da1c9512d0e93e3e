// lcm-spy plugin for ropetrack.rope_state_t: the nodes in a rotatable 3D view (seen nodes white,
// unseen magenta), the status by name. lcm-spy finds it by scanning the class path for
// lcm.spy.SpyPlugin implementations (ropetrack_lcmtypes.jar) and offers it in a channel's
// right-click menu.
package ropetrack.lcmspy;

import javax.swing.Action;
import javax.swing.JDesktopPane;

import lcm.spy.ChannelData;
import lcm.spy.SpyPlugin;
import ropetrack.rope_state_t;

public class RopeStatePlugin implements SpyPlugin {
  public RopeStatePlugin() {}

  @Override public boolean canHandle(long fingerprint) { return fingerprint == rope_state_t.LCM_FINGERPRINT; }

  @Override public Action getAction(JDesktopPane desktop, ChannelData channel) {
    return new ViewerAction("ropetrack: rope state, 3D view", "rope state", desktop, channel);
  }
}
