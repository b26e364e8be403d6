/* tests/sil/SpyTable.java — what lcm-spy makes of the stride types, for tests/sil/test_spy.sh.
 *
 *   java -cp LCM_JAR:JCHART2D_JAR:TYPES_JAR:CLASSES SpyTable spy [--lcm-url=URL]
 *       lcm-spy itself (lcm.spy.Spy, its window and its LCM subscription) in this JVM. When the
 *       JVM is told to end (SIGTERM, SIGINT), prints lcm-spy's channel table as it stands, one
 *       line per channel, sorted by name:
 *           channel NAME type CLASS received N undecodable E
 *       (CLASS "-" when lcm-spy found no type for the channel's fingerprint).
 *   java -cp LCM_JAR:TYPES_JAR:CLASSES SpyTable decode LOG
 *       decodes every message of the LCM log LOG as lcm-spy does: the type looked up by the
 *       message's fingerprint in lcm-spy's type database (the LCM types on the class path), the
 *       message read by that type's constructor, every byte of it used. Prints per channel
 *           channel NAME type CLASS[,CLASS...] decoded N failed F
 *       then "messages M decoded D" and, when one failed, the first failure with its reason.
 *       Exit status 0 when there was at least one message and every one decoded, 1 otherwise,
 *       2 for bad arguments or an unreadable log.
 */
import java.io.DataInput;
import java.io.EOFException;
import java.io.IOException;
import java.lang.reflect.Field;
import java.lang.reflect.InvocationTargetException;
import java.util.ArrayList;
import java.util.Map;
import java.util.TreeMap;
import java.util.TreeSet;

import lcm.lcm.LCMDataInputStream;
import lcm.logging.Log;
import lcm.spy.ChannelData;
import lcm.spy.LCMTypeDatabase;
import lcm.spy.Spy;

public final class SpyTable {
    private SpyTable() {}

    public static void main(String[] args) {
        if (args.length == 2 && args[0].equals("decode")) {
            System.exit(decode(args[1]));
        } else if ((args.length == 1 || args.length == 2) && args[0].equals("spy")) {
            String url = null;
            if (args.length == 2) {
                if (!args[1].startsWith("--lcm-url=")) usage();
                url = args[1].substring("--lcm-url=".length());
            }
            spy(url);
        } else {
            usage();
        }
    }

    private static void usage() {
        System.err.println("usage: SpyTable spy [--lcm-url=URL] | SpyTable decode LOG");
        System.exit(2);
    }

    /* ---- lcm-spy's table ----------------------------------------------------------------- */
    private static void spy(String url) {
        final Spy spy;
        final Field list;
        try {
            spy = new Spy(url);
            list = Spy.class.getDeclaredField("channelList");
            list.setAccessible(true);
        } catch (IOException | ReflectiveOperationException e) {
            System.err.println("SpyTable: cannot start lcm-spy: " + e);
            System.exit(1);
            return;
        }
        Runtime.getRuntime().addShutdownHook(new Thread(() -> printTable(spy, list)));
        /* lcm-spy's own threads (Swing, LCM) keep the JVM alive until it is told to end */
    }

    private static void printTable(Spy spy, Field list) {
        TreeMap<String, String> rows = new TreeMap<>();
        try {
            Object l = list.get(spy);
            ArrayList<?> copy;
            synchronized (l) {
                copy = new ArrayList<>((ArrayList<?>) l);
            }
            for (Object o : copy) {
                ChannelData cd = (ChannelData) o;
                rows.put(cd.name, String.format("channel %s type %s received %d undecodable %d", cd.name,
                                                cd.cls == null ? "-" : cd.cls.getName(), cd.nreceived, cd.nerrors));
            }
        } catch (IllegalAccessException | RuntimeException e) {
            System.out.println("SpyTable: cannot read lcm-spy's table: " + e);
        }
        for (String r : rows.values()) System.out.println(r);
        System.out.println("channels " + rows.size());
        System.out.flush();
    }

    /* ---- every message of a log ---------------------------------------------------------- */
    private static int decode(String path) {
        LCMTypeDatabase db = new LCMTypeDatabase();
        Log log;
        try {
            log = new Log(path, "r");
        } catch (IOException e) {
            System.err.println("SpyTable: " + path + ": " + e.getMessage());
            return 2;
        }
        TreeMap<String, TreeSet<String>> types = new TreeMap<>();
        TreeMap<String, long[]> counts = new TreeMap<>(); /* decoded, failed */
        long total = 0, good = 0;
        String first = null;
        for (;;) {
            Log.Event ev;
            try {
                ev = log.readNext();
            } catch (EOFException e) {
                break;
            } catch (IOException e) {
                if (first == null) first = "event " + (total + 1) + ": the log cannot be read on: " + e.getMessage();
                total++;
                break;
            }
            total++;
            long[] c = counts.computeIfAbsent(ev.channel, k -> new long[2]);
            types.computeIfAbsent(ev.channel, k -> new TreeSet<>());
            String why = null;
            try {
                LCMDataInputStream ins = new LCMDataInputStream(ev.data);
                long fp = ins.readLong();
                ins.reset();
                Class<?> cls = db.getClassByFingerprint(fp);
                if (cls == null) {
                    why = String.format("no LCM type on the class path has fingerprint %016x", fp);
                } else {
                    cls.getConstructor(DataInput.class).newInstance(ins);
                    if (ins.available() != 0) why = ins.available() + " bytes left over by " + cls.getName();
                    else types.get(ev.channel).add(cls.getName());
                }
            } catch (InvocationTargetException e) {
                why = "decoding failed: " + e.getCause();
            } catch (IOException | ReflectiveOperationException | RuntimeException e) {
                why = e.toString();
            }
            if (why == null) {
                c[0]++;
                good++;
            } else {
                c[1]++;
                if (first == null) first = "event " + ev.eventNumber + " on " + ev.channel + ": " + why;
            }
        }
        try {
            log.close();
        } catch (IOException e) {
            /* read only: nothing was lost */
        }
        for (Map.Entry<String, long[]> e : counts.entrySet()) {
            TreeSet<String> t = types.get(e.getKey());
            System.out.printf("channel %s type %s decoded %d failed %d%n", e.getKey(),
                              t.isEmpty() ? "-" : String.join(",", t), e.getValue()[0], e.getValue()[1]);
        }
        System.out.printf("messages %d decoded %d%n", total, good);
        if (first != null) System.out.println("first failure: " + first);
        return total > 0 && good == total ? 0 : 1;
    }
}
