// The action both plugins give lcm-spy: a window in Spy's desktop with a SceneView that shows the
// channel's newest decoded message. Spy stores it in ChannelData.last for every message it decodes;
// the view polls it (20 Hz), so it sees exactly what Spy sees, on whatever LCM URL Spy uses.
package ropetrack.lcmspy;

import java.awt.event.ActionEvent;
import javax.swing.AbstractAction;
import javax.swing.JDesktopPane;
import javax.swing.JInternalFrame;
import javax.swing.Timer;
import javax.swing.event.InternalFrameAdapter;
import javax.swing.event.InternalFrameEvent;

import lcm.spy.ChannelData;

class ViewerAction extends AbstractAction {
  private static final long serialVersionUID = 1L;
  static final int POLL_MS = 50;

  static final int PREFERRED_WIDTH = 640, PREFERRED_HEIGHT = 520;
  private final transient JDesktopPane desktop;
  private final transient ChannelData channel;
  private final String kind;

  ViewerAction(String label, String kind, JDesktopPane desktop, ChannelData channel) {
    super(label);
    this.desktop = desktop;
    this.channel = channel;
    this.kind = kind;
  }

  @Override public void actionPerformed(ActionEvent event) {
    final SceneView view = new SceneView();
    final JInternalFrame frame = new JInternalFrame(channel.name + " (" + kind + ")", true, true, true, true);
    frame.setName("ropetrack.lcmspy:" + channel.name);
    frame.add(view);
    // Inside Spy's desktop whatever its size (lcm-spy opens at about 500x400): a window larger
    // than the desktop cuts the rope's end and the axes off. The view lays out for its own size.
    int width = desktop.getWidth() > 0 ? Math.min(PREFERRED_WIDTH, desktop.getWidth()) : PREFERRED_WIDTH;
    int height = desktop.getHeight() > 0 ? Math.min(PREFERRED_HEIGHT, desktop.getHeight()) : PREFERRED_HEIGHT;
    frame.setSize(width, height);
    final Timer poll = new Timer(POLL_MS, e -> {
      Object last = channel.last;
      if (last != null && last != view.shown()) view.show(last);
    });
    frame.addInternalFrameListener(new InternalFrameAdapter() {
      @Override public void internalFrameClosed(InternalFrameEvent e) { poll.stop(); }
    });
    desktop.add(frame);
    frame.setVisible(true);
    try {
      frame.setSelected(true);
    } catch (java.beans.PropertyVetoException ignored) {
      // another frame keeps the focus; the view works all the same
    }
    Object last = channel.last;
    if (last != null) view.show(last);
    poll.start();
  }
}
