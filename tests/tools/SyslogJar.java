// tests/tools/syslog_test.sh: build/lib/lindy_lcmtypes.jar (the types lcm-spy is given) decodes
// every event of a run log with Debian's lcm.jar, by fingerprint, as lcm-spy does; prints
// "CHANNEL COUNT" per channel, or fails naming the event.
import java.io.EOFException;
import java.util.Map;
import java.util.TreeMap;

import lcm.logging.Log;

public class SyslogJar {
    public static void main(String[] args) throws Exception {
        Log log = new Log(args[0], "r");
        Map<String, Integer> count = new TreeMap<>();
        long n = 0;
        try {
            for (;; n++) {
                Log.Event e = log.readNext();
                switch (e.channel) {
                case "LINDY_CAN_FRAME": new lindy.canbus_frame_t(e.data); break;
                case "LINDY_GROUND_TRUTH": new lindy.ground_truth_t(e.data); break;
                case "LINDY_CTL_TELEMETRY": new lindy.ctl_telemetry_t(e.data); break;
                case "LINDY_ROI_REQUEST": new lindy.roi_request_t(e.data); break;
                case "LINDY_ROI_FRAME": new lindy.roi_frame_t(e.data); break;
                default: throw new IllegalStateException("event " + n + ": unknown channel " + e.channel);
                }
                count.merge(e.channel, 1, Integer::sum);
            }
        } catch (EOFException end) {
            // the log's end
        }
        for (Map.Entry<String, Integer> c : count.entrySet()) System.out.println(c.getKey() + " " + c.getValue());
    }
}
