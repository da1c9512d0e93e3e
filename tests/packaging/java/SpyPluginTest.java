// The lcm-spy plugins of ropetrack_lcmtypes.jar, driven the way lcm-spy drives them, on a real X
// display (run under xvfb-run): found by lcm.util.ClassDiscoverer over the class path as Spy finds
// them, each plugin's Action opened in a JDesktopPane with a ChannelData whose `last` holds a known
// message (Spy stores every decoded message there), the view painted into a BufferedImage and
// grabbed from the screen, and checked by content: every node's (point's) pixel at the place the
// view's projection gives has the node's (point's) colour, unseen nodes are magenta, the status is
// drawn by name (the text pixels match the expected string drawn with the same font), and a new
// message on the channel replaces the old one.
//
// usage: SpyPluginTest OUT_DIR               (writes OUT_DIR/*.png for a look; exit 1 on a failure)
//        SpyPluginTest --write-log FILE       (an LCM log with a rope state and a cloud, for Spy)
import java.awt.Color;
import java.awt.Component;
import java.awt.Container;
import java.awt.Graphics2D;
import java.awt.Point;
import java.awt.Rectangle;
import java.awt.RenderingHints;
import java.awt.Robot;
import java.awt.Toolkit;
import java.awt.geom.Point2D;
import java.awt.image.BufferedImage;
import java.io.File;
import java.util.ArrayList;
import java.util.List;
import java.util.concurrent.atomic.AtomicReference;
import javax.imageio.ImageIO;
import javax.swing.Action;
import javax.swing.JDesktopPane;
import javax.swing.JFrame;
import javax.swing.JInternalFrame;
import javax.swing.SwingUtilities;

import lcm.logging.Log;
import lcm.spy.ChannelData;
import lcm.spy.SpyPlugin;
import lcm.util.ClassDiscoverer;
import ropetrack.point_cloud_t;
import ropetrack.rope_state_t;
import ropetrack.tracker_status_t;
import ropetrack.gripper_state_t;
import ropetrack.lcmspy.GripperStatePlugin;
import ropetrack.lcmspy.PointCloudPlugin;
import ropetrack.lcmspy.RopeStatePlugin;
import ropetrack.lcmspy.SceneView;

public class SpyPluginTest {
  static int failures = 0;
  static File outDir;

  static void check(boolean ok, String what) {
    if (ok) {
      System.out.println("ok: " + what);
    } else {
      System.out.println("FAIL: " + what);
      ++failures;
    }
  }

  interface EdtCall<T> { T call() throws Exception; }

  static <T> T onEdt(EdtCall<T> call) throws Exception {
    AtomicReference<T> result = new AtomicReference<>();
    AtomicReference<Exception> error = new AtomicReference<>();
    SwingUtilities.invokeAndWait(() -> {
      try {
        result.set(call.call());
      } catch (Exception e) {
        error.set(e);
      }
    });
    if (error.get() != null) throw error.get();
    return result.get();
  }

  /** 21 nodes on a 3D arc (x across, y up and down, z in depth); nodes 8..12 unseen. */
  static rope_state_t rope(byte status, double shift, boolean allSeen) {
    rope_state_t m = new rope_state_t();
    m.utime = 1_700_000_000_000_000L;
    m.publish_utime = m.utime + 5000;
    m.sequence = 42;
    m.frame_name = "camera_optical";
    m.status = status;
    m.num_nodes = 21;
    m.rope_length = 0.9;
    m.positions = new double[m.num_nodes][3];
    m.velocities = new double[m.num_nodes][3];
    m.registered_positions = new double[m.num_nodes][3];
    m.visible = new boolean[m.num_nodes];
    for (int i = 0; i < m.num_nodes; ++i) {
      double t = Math.PI * i / (m.num_nodes - 1);
      m.positions[i] = new double[] {-0.4 * Math.cos(t) + shift, 0.1 - 0.25 * Math.sin(t), 1.0 + 0.15 * Math.sin(2 * t)};
      m.registered_positions[i] = m.positions[i].clone();
      m.visible[i] = allSeen || i < 8 || i > 12;
    }
    m.latency_ms = 3.5f;
    return m;
  }

  /** A 20 x 10 grid of points, the right half recovered. */
  static point_cloud_t cloud() {
    point_cloud_t m = new point_cloud_t();
    m.utime = 1_700_000_000_000_000L;
    m.frame_name = "camera_optical";
    m.num_points = 200;
    m.points = new float[m.num_points][3];
    m.source = new byte[m.num_points];
    for (int i = 0; i < m.num_points; ++i) {
      int col = i % 20, row = i / 20;
      m.points[i] = new float[] {-0.3f + 0.03f * col, -0.1f + 0.02f * row, 0.9f + 0.01f * col};
      m.source[i] = col >= 10 ? point_cloud_t.SOURCE_RECOVERED : point_cloud_t.SOURCE_OBSERVED;
    }
    return m;
  }

  static List<SpyPlugin> discoverPlugins() {
    List<SpyPlugin> plugins = new ArrayList<>();
    // What lcm.spy.Spy's PluginClassVisitor does: every class on the class path that implements
    // SpyPlugin, constructed with its no-argument constructor.
    ClassDiscoverer.findClasses((name, rawClass) -> {
      Class<?> cls = rawClass;  // the visitor's parameter is a raw Class
      for (Class<?> iface : cls.getInterfaces()) {
        if (iface.equals(SpyPlugin.class)) {
          try {
            plugins.add((SpyPlugin) cls.getConstructor().newInstance());
          } catch (ReflectiveOperationException e) {
            check(false, "construct plugin " + name + ": " + e);
          }
        }
      }
    });
    return plugins;
  }

  static SceneView findView(Container c) {
    for (Component child : c.getComponents()) {
      if (child instanceof SceneView) return (SceneView) child;
      if (child instanceof Container) {
        SceneView v = findView((Container) child);
        if (v != null) return v;
      }
    }
    return null;
  }

  static SceneView open(SpyPlugin plugin, JDesktopPane desktop, ChannelData cd) throws Exception {
    return onEdt(() -> {
      Action action = plugin.getAction(desktop, cd);
      check(action != null && String.valueOf(action.getValue(Action.NAME)).startsWith("ropetrack:"),
            plugin.getClass().getSimpleName() + " gives a named action");
      int before = desktop.getAllFrames().length;
      action.actionPerformed(null);
      JInternalFrame[] frames = desktop.getAllFrames();
      check(frames.length == before + 1, "the action opens one window in Spy's desktop");
      for (JInternalFrame f : frames)
        if (("ropetrack.lcmspy:" + cd.name).equals(f.getName())) {
          f.setLocation(0, 0);
          return findView(f.getContentPane());
        }
      return null;
    });
  }

  /** Waits until the view shows `message` (it polls ChannelData.last). */
  static boolean waitShown(SceneView view, Object message) throws Exception {
    long deadline = System.currentTimeMillis() + 5000;
    while (System.currentTimeMillis() < deadline) {
      if (onEdt(() -> view.shown() == message)) return true;
      Thread.sleep(20);
    }
    return false;
  }

  static BufferedImage render(SceneView view, String name) throws Exception {
    BufferedImage img = onEdt(() -> {
      BufferedImage i = new BufferedImage(view.getWidth(), view.getHeight(), BufferedImage.TYPE_INT_RGB);
      Graphics2D g = i.createGraphics();
      view.paint(g);
      g.dispose();
      return i;
    });
    ImageIO.write(img, "png", new File(outDir, name + ".png"));
    return img;
  }

  static int rgb(BufferedImage img, int x, int y) {
    if (x < 0 || y < 0 || x >= img.getWidth() || y >= img.getHeight()) return -1;
    return img.getRGB(x, y) & 0xffffff;
  }

  static int colour(Color c) { return c.getRGB() & 0xffffff; }

  /** Pixels of colour `c`, the legend's corner (bottom right, SceneView.LEGEND_WIDTH x LEGEND_HEIGHT) left out. */
  static int count(BufferedImage img, Color c) {
    int n = 0;
    for (int y = 0; y < img.getHeight(); ++y)
      for (int x = 0; x < img.getWidth(); ++x)
        if (rgb(img, x, y) == colour(c) &&
            !(x >= img.getWidth() - SceneView.LEGEND_WIDTH && y >= img.getHeight() - SceneView.LEGEND_HEIGHT)) ++n;
    return n;
  }

  /** Node i's colour at its projected place, for every node. */
  static void checkNodes(String what, BufferedImage img, SceneView view, rope_state_t m) throws Exception {
    int right = 0;
    StringBuilder wrong = new StringBuilder();
    for (int i = 0; i < m.num_nodes; ++i) {
      double[] p = m.positions[i];
      Point2D.Double s = onEdt(() -> view.project(p[0], p[1], p[2]));
      int x = (int) Math.round(s.x), y = (int) Math.round(s.y);
      int expected = colour(m.visible[i] ? SceneView.NODE_SEEN : SceneView.NODE_UNSEEN);
      if (rgb(img, x, y) == expected) ++right;
      else wrong.append(String.format(" node %d at (%d,%d) is %06x, expected %06x;", i, x, y, rgb(img, x, y), expected));
    }
    check(right == m.num_nodes, what + ": every node drawn in its colour where projected (" + right + "/" + m.num_nodes + ")" + wrong);
    int unseen = 0;
    for (boolean v : m.visible) if (!v) ++unseen;
    double disc = Math.PI * SceneView.NODE_DIAMETER * SceneView.NODE_DIAMETER / 4;
    int magenta = count(img, SceneView.NODE_UNSEEN);
    check(magenta >= 0.5 * unseen * disc && magenta <= 1.5 * unseen * disc + 1,
          what + ": " + unseen + " unseen nodes marked magenta (" + magenta + " px, about " + Math.round(unseen * disc) + " expected)");
  }

  /** Intersection over union of the TEXT-coloured pixels and the expected string drawn alike. */
  static double textMatch(BufferedImage img, String text) {
    BufferedImage expected = new BufferedImage(img.getWidth(), img.getHeight(), BufferedImage.TYPE_INT_RGB);
    Graphics2D g = expected.createGraphics();
    g.setColor(SceneView.BACKGROUND);
    g.fillRect(0, 0, img.getWidth(), img.getHeight());
    g.setRenderingHint(RenderingHints.KEY_TEXT_ANTIALIASING, RenderingHints.VALUE_TEXT_ANTIALIAS_OFF);
    g.setFont(SceneView.TEXT_FONT);
    g.setColor(SceneView.TEXT);
    g.drawString(text, SceneView.TEXT_ORIGIN.x, SceneView.TEXT_ORIGIN.y);
    Rectangle box = g.getFontMetrics().getStringBounds(text, g).getBounds();
    g.dispose();
    box.translate(SceneView.TEXT_ORIGIN.x, SceneView.TEXT_ORIGIN.y);
    box.grow(2, 2);
    int both = 0, either = 0, text_rgb = colour(SceneView.TEXT);
    for (int y = Math.max(0, box.y); y < Math.min(img.getHeight(), box.y + box.height); ++y)
      for (int x = Math.max(0, box.x); x < Math.min(img.getWidth(), box.x + box.width); ++x) {
        boolean a = rgb(img, x, y) == text_rgb, b = rgb(expected, x, y) == text_rgb;
        if (a && b) ++both;
        if (a || b) ++either;
      }
    return either == 0 ? 0 : (double) both / either;
  }

  static void checkScreen(String what, SceneView view, BufferedImage painted, List<Point> places) throws Exception {
    Robot robot = new Robot();
    int matched = 0;
    BufferedImage screen = null;
    for (int attempt = 0; attempt < 50 && matched < places.size(); ++attempt) {
      Toolkit.getDefaultToolkit().sync();
      Thread.sleep(100);
      Rectangle area = onEdt(() -> new Rectangle(view.getLocationOnScreen(), view.getSize()));
      screen = robot.createScreenCapture(area);
      matched = 0;
      for (Point p : places) if (rgb(screen, p.x, p.y) == rgb(painted, p.x, p.y)) ++matched;
    }
    if (screen != null) ImageIO.write(screen, "png", new File(outDir, what + "-screen.png"));
    check(matched == places.size(), what + ": the X display shows the same node pixels (" + matched + "/" + places.size() + ")");
  }

  static void testRope(SpyPlugin plugin, JDesktopPane desktop) throws Exception {
    ChannelData cd = new ChannelData();
    cd.name = "ROPETRACK_ROPE_STATE";
    cd.cls = rope_state_t.class;
    cd.fingerprint = rope_state_t.LCM_FINGERPRINT;
    rope_state_t first = rope(rope_state_t.STATUS_OCCLUDED, 0, false);
    cd.last = first;
    SceneView view = open(plugin, desktop, cd);
    check(view != null, "the rope window holds a SceneView");
    if (view == null) return;
    check(waitShown(view, first), "the view shows the channel's last message");
    BufferedImage img = render(view, "rope-occluded");
    checkNodes("occluded rope", img, view, first);
    String line = onEdt(view::statusLine);
    check(line.startsWith("OCCLUDED") && line.contains("21 nodes (16 seen)"), "status line names the status: " + line);
    double match = textMatch(img, line);
    check(match > 0.9, "the status line is drawn (text pixels match " + String.format("%.2f", match) + ")");
    Point2D.Double middle = onEdt(() -> view.project(0, 0.1, 1.0));
    check(rgb(img, (int) middle.x, (int) middle.y) == colour(SceneView.BACKGROUND), "inside the arc is background");
    List<Point> places = new ArrayList<>();
    for (double[] p : first.positions) {
      Point2D.Double s = onEdt(() -> view.project(p[0], p[1], p[2]));
      places.add(new Point((int) Math.round(s.x), (int) Math.round(s.y)));
    }
    checkScreen("rope", view, img, places);

    // A new message on the channel: Spy replaces ChannelData.last, the view follows.
    rope_state_t second = rope(rope_state_t.STATUS_LOST, 0.2, true);
    cd.last = second;
    check(waitShown(view, second), "the view follows a new message on the channel");
    img = render(view, "rope-lost");
    checkNodes("lost rope", img, view, second);
    String lost = onEdt(view::statusLine);
    check(lost.startsWith("LOST"), "status line names the new status: " + lost);
    check(textMatch(img, lost) > 0.9 && textMatch(img, line) < 0.9, "the new status is drawn, the old one is gone");

    // A rotated view: the nodes move where the projection says, still in their colours.
    onEdt(() -> { view.setView(0.6, 0.5); return null; });
    cd.last = first;
    check(waitShown(view, first), "back to the first message");
    img = render(view, "rope-rotated");
    checkNodes("rotated view", img, view, first);
    Point2D.Double end = onEdt(() -> view.project(first.positions[0][0], first.positions[0][1], first.positions[0][2]));
    check(Math.abs(end.x - places.get(0).x) + Math.abs(end.y - places.get(0).y) > 5, "rotating the view moves the nodes");

    // No state yet: no nodes, the status by name.
    rope_state_t empty = new rope_state_t();
    empty.frame_name = "camera_optical";
    empty.status = rope_state_t.STATUS_CAPTURING_BACKGROUND;
    empty.positions = new double[0][3];
    empty.velocities = new double[0][3];
    empty.registered_positions = new double[0][3];
    empty.visible = new boolean[0];
    cd.last = empty;
    check(waitShown(view, empty), "an empty state is shown");
    img = render(view, "rope-empty");
    check(count(img, SceneView.NODE_SEEN) == 0 && count(img, SceneView.NODE_UNSEEN) == 0, "no nodes drawn without a state");
    String none = onEdt(view::statusLine);
    check(none.startsWith("CAPTURING_BACKGROUND") && textMatch(img, none) > 0.9, "empty state: " + none);
  }

  /** In lcm-spy's own window size (500x400) the rope window fits, and every node is inside it. */
  static void testSmallDesktop(SpyPlugin plugin) throws Exception {
    JDesktopPane small = onEdt(() -> {
      JFrame frame = new JFrame("SpyPluginTest small");
      JDesktopPane d = new JDesktopPane();
      frame.setContentPane(d);
      frame.setSize(500, 400);
      frame.setLocation(0, 0);
      frame.setVisible(true);
      return d;
    });
    ChannelData cd = new ChannelData();
    cd.name = "ROPETRACK_ROPE_STATE_SMALL";
    cd.cls = rope_state_t.class;
    cd.fingerprint = rope_state_t.LCM_FINGERPRINT;
    rope_state_t m = rope(rope_state_t.STATUS_TRACKING, 0, false);
    cd.last = m;
    SceneView view = open(plugin, small, cd);
    check(view != null, "the rope window opens in a 500x400 desktop");
    if (view == null) return;
    check(waitShown(view, m), "the small view shows the message");
    JInternalFrame[] frames = small.getAllFrames();
    boolean fits = frames.length == 1 && frames[0].getWidth() <= small.getWidth() && frames[0].getHeight() <= small.getHeight();
    check(fits, "the window fits the desktop (" + (frames.length > 0 ? frames[0].getSize() : null) + " in " + small.getSize() + ")");
    BufferedImage img = render(view, "rope-small-desktop");
    int inside = 0;
    for (int i = 0; i < m.num_nodes; ++i) {
      final int k = i;
      Point2D.Double q = onEdt(() -> view.project(m.positions[k][0], m.positions[k][1], m.positions[k][2]));
      if (q.x >= 0 && q.y >= 0 && q.x < img.getWidth() && q.y < img.getHeight()) ++inside;
    }
    check(inside == m.num_nodes, "every node (the rope's ends included) is inside the view (" + inside + "/" + m.num_nodes + ")");
    Point2D.Double first = onEdt(() -> view.project(m.positions[0][0], m.positions[0][1], m.positions[0][2]));
    int ringed = 0, reach = SceneView.FIRST_RING_DIAMETER / 2 + 2;
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx)
        if (rgb(img, (int) Math.round(first.x) + dx, (int) Math.round(first.y) + dy) == colour(SceneView.FIRST_NODE)) ++ringed;
    check(ringed >= 20, "node 0 is ringed (" + ringed + " ring pixels)");
  }

  static void testCloud(SpyPlugin plugin, JDesktopPane desktop) throws Exception {
    ChannelData cd = new ChannelData();
    cd.name = "ROPETRACK_CLOUD";
    cd.cls = point_cloud_t.class;
    cd.fingerprint = point_cloud_t.LCM_FINGERPRINT;
    point_cloud_t m = cloud();
    cd.last = m;
    SceneView view = open(plugin, desktop, cd);
    check(view != null, "the cloud window holds a SceneView");
    if (view == null) return;
    check(waitShown(view, m), "the cloud view shows the channel's last message");
    BufferedImage img = render(view, "cloud");
    int right = 0;
    for (int i = 0; i < m.num_points; ++i) {
      float[] p = m.points[i];
      Point2D.Double s = onEdt(() -> view.project(p[0], p[1], p[2]));
      int expected = colour(m.source[i] == point_cloud_t.SOURCE_RECOVERED ? SceneView.POINT_RECOVERED : SceneView.POINT_OBSERVED);
      if (rgb(img, (int) Math.round(s.x), (int) Math.round(s.y)) == expected) ++right;
    }
    check(right == m.num_points, "every point drawn in its source's colour where projected (" + right + "/" + m.num_points + ")");
    int cyan = count(img, SceneView.POINT_OBSERVED), yellow = count(img, SceneView.POINT_RECOVERED);
    int area = SceneView.POINT_SIZE * SceneView.POINT_SIZE;
    check(cyan >= 100 && cyan <= 100 * area && yellow >= 100 && yellow <= 100 * area,
          "100 observed (cyan, " + cyan + " px) and 100 recovered (yellow, " + yellow + " px) points");
    String line = onEdt(view::statusLine);
    check(line.equals("200 points: 100 observed, 100 recovered"), "cloud line: " + line);
    check(textMatch(img, line) > 0.9, "the cloud line is drawn");
  }

  static void testGrippers(SpyPlugin plugin, JDesktopPane desktop) throws Exception {
    ChannelData cd = new ChannelData();
    cd.name = "ROPETRACK_GRIPPERS";
    cd.cls = gripper_state_t.class;
    cd.fingerprint = gripper_state_t.LCM_FINGERPRINT;
    gripper_state_t m = new gripper_state_t();
    m.utime = 1_700_000_000_000_000L;
    m.frame_name = "camera_optical";
    m.num_grippers = 2;
    m.id = new int[] {0, 1};
    m.closed = new boolean[] {true, false};
    m.position = new double[][] {{-0.2, 0.0, 1.0}, {0.2, 0.05, 1.0}};
    m.orientation = new double[][] {{0, 0, 0, 1}, {0, 0, 0, 1}};
    cd.last = m;
    SceneView view = open(plugin, desktop, cd);
    check(view != null, "the gripper window holds a SceneView");
    if (view == null) return;
    check(waitShown(view, m), "the gripper view shows the channel's last message");
    BufferedImage img = render(view, "grippers");
    Point2D.Double closed = onEdt(() -> view.project(-0.2, 0.0, 1.0));
    Point2D.Double open = onEdt(() -> view.project(0.2, 0.05, 1.0));
    int green = colour(SceneView.GRIPPER);
    check(rgb(img, (int) Math.round(closed.x), (int) Math.round(closed.y)) == green, "a closed gripper is a filled green disc");
    check(rgb(img, (int) Math.round(open.x), (int) Math.round(open.y)) != green, "an open gripper is a ring (its centre is background)");
    check(rgb(img, (int) Math.round(open.x) + SceneView.GRIPPER_DIAMETER / 2, (int) Math.round(open.y)) == green,
          "an open gripper's ring is green");
    String line = onEdt(view::statusLine);
    check(line.equals("2 grippers (1 closed)"), "gripper line: " + line);
    check(textMatch(img, line) > 0.9, "the gripper line is drawn");
  }

  static void writeLog(String path) throws Exception {
    Log log = new Log(path, "rw");
    long t = 1_700_000_000_000_000L;
    for (int i = 0; i < 5; ++i) {
      log.write(t + i * 33_000, "ROPETRACK_ROPE_STATE", rope(rope_state_t.STATUS_TRACKING, 0.01 * i, i % 2 == 0));
      log.write(t + i * 33_000 + 1, "ROPETRACK_CLOUD", cloud());
    }
    log.close();
  }

  public static void main(String[] args) throws Exception {
    if (args.length == 2 && args[0].equals("--write-log")) {
      writeLog(args[1]);
      return;
    }
    if (args.length != 1) {
      System.err.println("usage: SpyPluginTest OUT_DIR | --write-log FILE");
      System.exit(2);
    }
    outDir = new File(args[0]);
    outDir.mkdirs();

    List<SpyPlugin> plugins = discoverPlugins();
    SpyPlugin rope = null, cloud = null, grippers = null;
    for (SpyPlugin p : plugins) {
      if (p instanceof RopeStatePlugin) rope = p;
      if (p instanceof PointCloudPlugin) cloud = p;
      if (p instanceof GripperStatePlugin) grippers = p;
    }
    check(rope != null && cloud != null && grippers != null,
          "lcm-spy's class-path scan finds the three plugins (" + plugins.size() + " plugins)");
    if (rope == null || cloud == null || grippers == null) System.exit(1);
    check(grippers.canHandle(gripper_state_t.LCM_FINGERPRINT) && !grippers.canHandle(rope_state_t.LCM_FINGERPRINT),
          "the gripper plugin handles gripper_state_t only");
    check(rope.canHandle(rope_state_t.LCM_FINGERPRINT) && !rope.canHandle(point_cloud_t.LCM_FINGERPRINT)
              && !rope.canHandle(tracker_status_t.LCM_FINGERPRINT), "the rope plugin handles rope_state_t only");
    check(cloud.canHandle(point_cloud_t.LCM_FINGERPRINT) && !cloud.canHandle(rope_state_t.LCM_FINGERPRINT),
          "the cloud plugin handles point_cloud_t only");

    JDesktopPane desktop = onEdt(() -> {
      JFrame frame = new JFrame("SpyPluginTest");
      JDesktopPane d = new JDesktopPane();
      frame.setContentPane(d);
      frame.setSize(1000, 800);
      frame.setLocation(0, 0);
      frame.setVisible(true);
      return d;
    });
    testRope(rope, desktop);
    testSmallDesktop(rope);
    // the cloud window on top of the rope's
    testCloud(cloud, desktop);
    testGrippers(grippers, desktop);
    System.out.println(failures == 0 ? "all checks passed" : failures + " checks failed");
    System.exit(failures == 0 ? 0 : 1);
  }
}
