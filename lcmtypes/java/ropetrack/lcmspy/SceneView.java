// lcm-spy view of ropetrack messages: a rope_state_t (nodes, seen and unseen), a gripper_state_t or a point_cloud_t
// (observed and recovered points), drawn as a rotatable orthographic 3D view of the camera optical
// frame (x right, y down, z forward). The default view is the camera's own (looking along +z);
// drag to rotate, wheel to zoom, double-click to reset.
package ropetrack.lcmspy;

import java.awt.BasicStroke;
import java.awt.Color;
import java.awt.Dimension;
import java.awt.Font;
import java.awt.Graphics;
import java.awt.Graphics2D;
import java.awt.Point;
import java.awt.RenderingHints;
import java.awt.event.MouseAdapter;
import java.awt.event.MouseEvent;
import java.awt.event.MouseWheelEvent;
import java.awt.geom.Point2D;
import javax.swing.JPanel;

import ropetrack.gripper_state_t;
import ropetrack.point_cloud_t;
import ropetrack.rope_state_t;

public class SceneView extends JPanel {
  private static final long serialVersionUID = 1L;

  public static final Color BACKGROUND = new Color(24, 24, 28);
  public static final Color TEXT = new Color(240, 240, 240);
  public static final Color ROPE_LINE = new Color(150, 150, 150);
  /** The overlay colours of `ropetrack view`: nodes white, unseen nodes magenta. */
  public static final Color NODE_SEEN = new Color(255, 255, 255);
  public static final Color NODE_UNSEEN = new Color(255, 0, 255);
  /** Observed points cyan, recovered points yellow (as in `ropetrack view`). */
  public static final Color POINT_OBSERVED = new Color(0, 255, 255);
  public static final Color POINT_RECOVERED = new Color(255, 255, 0);
  public static final Color GRIPPER = new Color(60, 220, 80);  // filled when closed, a ring when open
  /** Node 0 is ringed in this colour and labelled "0", the last node labelled with its index. */
  public static final Color FIRST_NODE = new Color(255, 170, 0);
  public static final int FIRST_RING_DIAMETER = 17;
  /** The legend's corner, bottom right. */
  public static final int LEGEND_WIDTH = 124, LEGEND_HEIGHT = 52;
  public static final int GRIPPER_DIAMETER = 15;
  public static final int NODE_DIAMETER = 9;
  public static final int POINT_SIZE = 3;
  public static final Font TEXT_FONT = new Font(Font.SANS_SERIF, Font.BOLD, 14);
  /** Baseline of the first text line. */
  public static final Point TEXT_ORIGIN = new Point(10, 20);
  private static final int MARGIN = 24;
  private static final int TOP = 56;  // room for the two text lines

  private rope_state_t rope;
  private point_cloud_t cloud;
  private gripper_state_t grippers;
  private Object shown;
  private double yaw = 0, pitch = 0, zoom = 1;
  private Point dragFrom;

  // The layout of the last paint (or project call): centre of the data, scale, screen centre.
  private double[] centre = {0, 0, 0};
  private double scale = 1;
  private double screenX = 0, screenY = 0;

  public SceneView() {
    setBackground(BACKGROUND);
    setPreferredSize(new Dimension(640, 480));
    MouseAdapter mouse = new MouseAdapter() {
      @Override public void mousePressed(MouseEvent e) { dragFrom = e.getPoint(); }
      @Override public void mouseDragged(MouseEvent e) {
        if (dragFrom == null) return;
        yaw += 0.01 * (e.getX() - dragFrom.x);
        pitch -= 0.01 * (e.getY() - dragFrom.y);
        dragFrom = e.getPoint();
        repaint();
      }
      @Override public void mouseClicked(MouseEvent e) {
        if (e.getClickCount() == 2) { yaw = 0; pitch = 0; zoom = 1; repaint(); }
      }
      @Override public void mouseWheelMoved(MouseWheelEvent e) {
        zoom *= Math.pow(1.1, -e.getWheelRotation());
        repaint();
      }
    };
    addMouseListener(mouse);
    addMouseMotionListener(mouse);
    addMouseWheelListener(mouse);
  }

  /** Shows `message` if it is a rope_state_t or point_cloud_t; returns false for anything else. */
  public boolean show(Object message) {
    if (message instanceof rope_state_t) {
      rope = (rope_state_t) message;
      cloud = null;
      grippers = null;
    } else if (message instanceof point_cloud_t) {
      cloud = (point_cloud_t) message;
      rope = null;
      grippers = null;
    } else if (message instanceof gripper_state_t) {
      grippers = (gripper_state_t) message;
      rope = null;
      cloud = null;
    } else {
      return false;
    }
    shown = message;
    repaint();
    return true;
  }

  /** The message shown (null before the first). */
  public Object shown() { return shown; }

  public void setView(double yawRadians, double pitchRadians) {
    yaw = yawRadians;
    pitch = pitchRadians;
    repaint();
  }

  public static String statusName(int status) {
    switch (status) {
      case rope_state_t.STATUS_CAPTURING_BACKGROUND: return "CAPTURING_BACKGROUND";
      case rope_state_t.STATUS_INITIALIZING: return "INITIALIZING";
      case rope_state_t.STATUS_TRACKING: return "TRACKING";
      case rope_state_t.STATUS_OCCLUDED: return "OCCLUDED";
      case rope_state_t.STATUS_LOST: return "LOST";
      default: return "status " + status;
    }
  }

  /** The first text line: the rope's status by name, or the cloud's point counts. */
  public String statusLine() {
    if (rope != null) {
      int seen = 0;
      for (int i = 0; i < rope.num_nodes; ++i) if (rope.visible[i]) ++seen;
      return String.format("%s  %d nodes (%d seen)  length %.3f m", statusName(rope.status), rope.num_nodes, seen,
                           rope.rope_length);
    }
    if (cloud != null) {
      int recovered = 0;
      for (int i = 0; i < cloud.num_points; ++i) if (cloud.source[i] == point_cloud_t.SOURCE_RECOVERED) ++recovered;
      return String.format("%d points: %d observed, %d recovered", cloud.num_points, cloud.num_points - recovered,
                           recovered);
    }
    if (grippers != null) {
      int closed = 0;
      for (int i = 0; i < grippers.num_grippers; ++i) if (grippers.closed[i]) ++closed;
      return String.format("%d grippers (%d closed)", grippers.num_grippers, closed);
    }
    return "waiting for a message";
  }

  /** The second text line: frame, time and latency. */
  public String detailLine() {
    if (rope != null)
      return String.format("seq %d  t=%.3f s  latency %.1f ms  frame %s", rope.sequence, rope.utime * 1e-6,
                           rope.latency_ms, rope.frame_name);
    if (cloud != null) return String.format("t=%.3f s  frame %s", cloud.utime * 1e-6, cloud.frame_name);
    if (grippers != null) return String.format("t=%.3f s  frame %s", grippers.utime * 1e-6, grippers.frame_name);
    return "";
  }

  private double[] rotate(double x, double y, double z) {
    // Ry(yaw) then Rx(pitch), about the data's centre; screen x = x', screen y = y' (y is down).
    double dx = x - centre[0], dy = y - centre[1], dz = z - centre[2];
    double cy = Math.cos(yaw), sy = Math.sin(yaw);
    double x1 = cy * dx + sy * dz, z1 = -sy * dx + cy * dz;
    double cp = Math.cos(pitch), sp = Math.sin(pitch);
    double y2 = cp * dy - sp * z1, z2 = sp * dy + cp * z1;
    return new double[] {x1, y2, z2};
  }

  private int count() {
    return rope != null ? rope.num_nodes : cloud != null ? cloud.num_points : grippers != null ? grippers.num_grippers : 0;
  }

  private double[] point(int i) {
    if (rope != null) return rope.positions[i];
    if (grippers != null) return grippers.position[i];
    float[] p = cloud.points[i];
    return new double[] {p[0], p[1], p[2]};
  }

  /** Fits the current data into the panel for the current view. */
  private void layout(int width, int height) {
    int n = count();
    double[] lo = {Double.MAX_VALUE, Double.MAX_VALUE, Double.MAX_VALUE};
    double[] hi = {-Double.MAX_VALUE, -Double.MAX_VALUE, -Double.MAX_VALUE};
    int finite = 0;
    for (int i = 0; i < n; ++i) {
      double[] p = point(i);
      if (!(Double.isFinite(p[0]) && Double.isFinite(p[1]) && Double.isFinite(p[2]))) continue;
      ++finite;
      for (int k = 0; k < 3; ++k) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); }
    }
    if (finite == 0) { centre = new double[] {0, 0, 0}; scale = 1; screenX = width / 2.0; screenY = height / 2.0; return; }
    centre = new double[] {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2};
    double maxX = 1e-6, maxY = 1e-6;
    for (int i = 0; i < n; ++i) {
      double[] p = point(i);
      if (!(Double.isFinite(p[0]) && Double.isFinite(p[1]) && Double.isFinite(p[2]))) continue;
      double[] r = rotate(p[0], p[1], p[2]);
      maxX = Math.max(maxX, Math.abs(r[0]));
      maxY = Math.max(maxY, Math.abs(r[1]));
    }
    double halfW = Math.max(1, (width - 2 * MARGIN) / 2.0), halfH = Math.max(1, (height - TOP - MARGIN) / 2.0);
    scale = zoom * Math.min(halfW / maxX, halfH / maxY);
    screenX = width / 2.0;
    screenY = TOP + halfH;
  }

  /** Where a point of the camera frame is drawn in this panel, for the current size, view and data. */
  public Point2D.Double project(double x, double y, double z) {
    layout(getWidth(), getHeight());
    return projectLaidOut(x, y, z);
  }

  private Point2D.Double projectLaidOut(double x, double y, double z) {
    double[] r = rotate(x, y, z);
    return new Point2D.Double(screenX + scale * r[0], screenY + scale * r[1]);
  }

  @Override protected void paintComponent(Graphics graphics) {
    super.paintComponent(graphics);
    Graphics2D g = (Graphics2D) graphics.create();
    // No antialiasing: node and point colours stay exact (the tests read them back).
    g.setRenderingHint(RenderingHints.KEY_ANTIALIASING, RenderingHints.VALUE_ANTIALIAS_OFF);
    g.setRenderingHint(RenderingHints.KEY_TEXT_ANTIALIASING, RenderingHints.VALUE_TEXT_ANTIALIAS_OFF);
    int width = getWidth(), height = getHeight();
    g.setColor(BACKGROUND);
    g.fillRect(0, 0, width, height);
    layout(width, height);
    if (rope != null) {
      paintRope(g);
      if (rope.num_nodes > 0) paintLegend(g, width, height);
    }
    if (cloud != null) paintCloud(g);
    if (grippers != null) paintGrippers(g);
    paintAxes(g, height);
    g.setFont(TEXT_FONT);
    g.setColor(TEXT);
    g.drawString(statusLine(), TEXT_ORIGIN.x, TEXT_ORIGIN.y);
    g.setFont(TEXT_FONT.deriveFont(Font.PLAIN, 12f));
    g.drawString(detailLine(), TEXT_ORIGIN.x, TEXT_ORIGIN.y + 20);
    g.dispose();
  }

  private static boolean finite(double[] p) {
    return Double.isFinite(p[0]) && Double.isFinite(p[1]) && Double.isFinite(p[2]);
  }

  private void paintRope(Graphics2D g) {
    g.setColor(ROPE_LINE);
    g.setStroke(new BasicStroke(2f));
    Point2D.Double previous = null;
    for (int i = 0; i < rope.num_nodes; ++i) {
      double[] p = rope.positions[i];
      if (!finite(p)) { previous = null; continue; }
      Point2D.Double s = projectLaidOut(p[0], p[1], p[2]);
      if (previous != null) g.drawLine((int) Math.round(previous.x), (int) Math.round(previous.y),
                                       (int) Math.round(s.x), (int) Math.round(s.y));
      previous = s;
    }
    int r = NODE_DIAMETER / 2;
    for (int i = 0; i < rope.num_nodes; ++i) {
      double[] p = rope.positions[i];
      if (!finite(p)) continue;
      Point2D.Double s = projectLaidOut(p[0], p[1], p[2]);
      int cx = (int) Math.round(s.x), cy = (int) Math.round(s.y);
      g.setColor(rope.visible[i] ? NODE_SEEN : NODE_UNSEEN);
      g.fillOval(cx - r, cy - r, NODE_DIAMETER, NODE_DIAMETER);
      if (i == 0 || i == rope.num_nodes - 1) {
        // The rope's order, as the overlay of `ropetrack view` shows it: node 0 ringed.
        g.setColor(FIRST_NODE);
        g.setFont(TEXT_FONT.deriveFont(Font.PLAIN, 11f));
        if (i == 0) {
          int ring = FIRST_RING_DIAMETER / 2;
          g.setStroke(new BasicStroke(2f));
          g.drawOval(cx - ring, cy - ring, FIRST_RING_DIAMETER, FIRST_RING_DIAMETER);
        }
        g.drawString(Integer.toString(i), cx + FIRST_RING_DIAMETER / 2 + 2, cy - FIRST_RING_DIAMETER / 2);
      }
    }
  }

  /** The legend, bottom right: what the colours mean. */
  private void paintLegend(Graphics2D g, int width, int height) {
    String[] labels = {"seen node", "unseen node", "node 0 (ringed)"};
    Color[] colours = {NODE_SEEN, NODE_UNSEEN, FIRST_NODE};
    g.setFont(TEXT_FONT.deriveFont(Font.PLAIN, 11f));
    int x = width - LEGEND_WIDTH + 4, y = height - 12 - 14 * (labels.length - 1);
    for (int k = 0; k < labels.length; ++k) {
      g.setColor(colours[k]);
      g.fillRect(x, y + 14 * k - 8, 8, 8);
      g.setColor(TEXT);
      g.drawString(labels[k], x + 12, y + 14 * k);
    }
  }

  private void paintGrippers(Graphics2D g) {
    int r = GRIPPER_DIAMETER / 2;
    g.setStroke(new BasicStroke(3f));
    for (int i = 0; i < grippers.num_grippers; ++i) {
      double[] p = grippers.position[i];
      if (!finite(p)) continue;
      Point2D.Double s = projectLaidOut(p[0], p[1], p[2]);
      int cx = (int) Math.round(s.x), cy = (int) Math.round(s.y);
      g.setColor(GRIPPER);
      if (grippers.closed[i]) g.fillOval(cx - r, cy - r, GRIPPER_DIAMETER, GRIPPER_DIAMETER);
      else g.drawOval(cx - r, cy - r, GRIPPER_DIAMETER, GRIPPER_DIAMETER);
      g.drawString("G" + grippers.id[i], cx + r + 4, cy + 5);
    }
  }

  private void paintCloud(Graphics2D g) {
    int half = POINT_SIZE / 2;
    for (int i = 0; i < cloud.num_points; ++i) {
      float[] p = cloud.points[i];
      if (!(Float.isFinite(p[0]) && Float.isFinite(p[1]) && Float.isFinite(p[2]))) continue;
      Point2D.Double s = projectLaidOut(p[0], p[1], p[2]);
      g.setColor(cloud.source[i] == point_cloud_t.SOURCE_RECOVERED ? POINT_RECOVERED : POINT_OBSERVED);
      g.fillRect((int) Math.round(s.x) - half, (int) Math.round(s.y) - half, POINT_SIZE, POINT_SIZE);
    }
  }

  /** The camera axes at the bottom-left corner: x red, y green, z blue (z is a dot in the camera's view). */
  private void paintAxes(Graphics2D g, int height) {
    double[] saved = centre;
    centre = new double[] {0, 0, 0};
    int ox = 16, oy = height - 24, length = 14;
    Color[] colours = {new Color(230, 60, 60), new Color(60, 200, 60), new Color(80, 120, 255)};
    String[] names = {"x", "y", "z"};
    g.setStroke(new BasicStroke(1f));
    g.setFont(TEXT_FONT.deriveFont(Font.PLAIN, 10f));
    for (int k = 0; k < 3; ++k) {
      double[] axis = {0, 0, 0};
      axis[k] = 1;
      double[] r = rotate(axis[0], axis[1], axis[2]);
      int ex = ox + (int) Math.round(length * r[0]), ey = oy + (int) Math.round(length * r[1]);
      g.setColor(colours[k]);
      g.drawLine(ox, oy, ex, ey);
      g.drawString(names[k], ex + 2, ey);
    }
    centre = saved;
  }
}
