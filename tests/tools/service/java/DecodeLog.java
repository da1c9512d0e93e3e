// Decodes every event of an LCM log the way lcm-spy does: the type is looked up by its
// fingerprint in lcm.spy.LCMTypeDatabase (which scans the class path, i.e. ropetrack_lcmtypes.jar),
// then constructed from the bytes. Prints "CHANNEL TYPE COUNT" per channel; exits 1 if an event
// has no known type or fails to decode, or if a decoded message is inconsistent.
import java.io.EOFException;
import java.lang.reflect.Constructor;
import java.nio.ByteBuffer;
import java.util.Map;
import java.util.TreeMap;

import lcm.logging.Log;
import lcm.spy.LCMTypeDatabase;

public class DecodeLog {
  static void check(boolean ok, String what) {
    if (!ok) throw new IllegalStateException(what);
  }

  static void validate(Object msg) {
    if (msg instanceof ropetrack.rope_state_t) {
      ropetrack.rope_state_t m = (ropetrack.rope_state_t) msg;
      check(m.positions.length == m.num_nodes && m.visible.length == m.num_nodes, "rope_state_t: node arrays");
      for (double[] p : m.positions) check(p.length == 3 && !Double.isNaN(p[0] + p[1] + p[2]), "rope_state_t: position");
    } else if (msg instanceof ropetrack.point_cloud_t) {
      ropetrack.point_cloud_t m = (ropetrack.point_cloud_t) msg;
      check(m.points.length == m.num_points && m.source.length == m.num_points, "point_cloud_t: arrays");
    } else if (msg instanceof ropetrack.tracker_status_t) {
      ropetrack.tracker_status_t m = (ropetrack.tracker_status_t) msg;
      check(m.stage_names.length == m.num_stages, "tracker_status_t: stages");
      check(m.frames_tracked <= m.frames_received, "tracker_status_t: tracked <= received");
    } else if (msg instanceof ropetrack.rgbd_frame_t) {
      ropetrack.rgbd_frame_t m = (ropetrack.rgbd_frame_t) msg;
      check(m.color.data.length == m.color.size && m.depth.data.length == m.depth.size, "rgbd_frame_t: image sizes");
      check(m.depth.pixelformat == bot_core.image_t.PIXEL_FORMAT_LE_GRAY16, "rgbd_frame_t: depth format");
      check(m.depth.size == m.camera.width * m.camera.height * 2, "rgbd_frame_t: depth payload");
    }
  }

  public static void main(String[] args) throws Exception {
    if (args.length != 1) {
      System.err.println("usage: DecodeLog FILE.lcmlog");
      System.exit(2);
    }
    LCMTypeDatabase types = new LCMTypeDatabase();
    Log log = new Log(args[0], "r");
    Map<String, String> typeOf = new TreeMap<>();
    Map<String, Integer> count = new TreeMap<>();
    int failures = 0;
    while (true) {
      Log.Event event;
      try {
        event = log.readNext();
      } catch (EOFException end) {
        break;
      }
      try {
        long fingerprint = ByteBuffer.wrap(event.data, 0, 8).getLong();
        Class<?> type = types.getClassByFingerprint(fingerprint);
        check(type != null, "no type with fingerprint " + Long.toHexString(fingerprint));
        Constructor<?> decode = type.getConstructor(byte[].class);
        Object msg = decode.newInstance((Object) event.data);
        validate(msg);
        typeOf.put(event.channel, type.getName());
        count.merge(event.channel, 1, Integer::sum);
      } catch (Exception e) {
        Throwable cause = e.getCause() != null ? e.getCause() : e;
        System.err.println("event " + event.eventNumber + " on " + event.channel + ": " + cause);
        ++failures;
      }
    }
    for (String channel : count.keySet()) {
      System.out.println(channel + " " + typeOf.get(channel) + " " + count.get(channel));
    }
    System.exit(failures == 0 ? 0 : 1);
  }
}
