// The .NET bindings (samples/unity/Runtime/Core, assembly Loopfield.dll) against the built C ABI,
// on the committed golden assets of tests/field/data (10 x 7 x 5 voxels of 0.5 from (-1, 2, 0.25),
// K = 7, codec pred; smooth_v1_3.lfld is format 1.3, turbulent_v1_{0,1,2}.lfld the older ones).
//
// usage: mono LoopfieldTests.exe ASSET TMP_DIR [HEADER_VERSION]
//   ASSET           smooth_v1_3.lfld (its directory's turbulent_v1_*.lfld are read too)
//   TMP_DIR         an existing directory for files the test writes
//   HEADER_VERSION  "major.minor.patch" of capi/include/loopfield.h, to compare with Native's
// Exit status 0 when every check passed, 1 otherwise; the last line is a summary.
using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using System.Reflection;
using System.Runtime.ExceptionServices;
using System.Runtime.InteropServices;
using System.Threading;
using Loopfield;

static class LoopfieldTests
{
    static int passed, failed;
    static string assetPath, tmpDir;

    static void Check(bool ok, string what)
    {
        if (ok) ++passed;
        else
        {
            ++failed;
            Console.WriteLine("FAIL: " + what);
        }
    }

    /// <summary>Runs `action`, which must throw exactly E (or a subclass); `accept` checks it further.</summary>
    static E Throws<E>(string what, Action action, Func<E, bool> accept = null) where E : Exception
    {
        try
        {
            action();
        }
        catch (E e)
        {
            bool ok = accept == null || accept(e);
            Check(ok, $"{what}: {e.GetType().Name} \"{e.Message}\" not as expected");
            return e;
        }
        catch (Exception e)
        {
            Check(false, $"{what}: threw {e.GetType().Name} \"{e.Message}\", not {typeof(E).Name}");
            return null;
        }
        Check(false, $"{what}: no exception, {typeof(E).Name} expected");
        return null;
    }

    static void Section(string name, Action body)
    {
        try
        {
            body();
        }
        catch (EntryPointNotFoundException e)
        {
            Check(false, $"{name}: the library lacks a function the bindings declare ({e.Message})");
        }
        catch (Exception e)
        {
            Check(false, $"{name}: unexpected {e.GetType().Name}: {e.Message}\n{e.StackTrace}");
        }
    }

    static bool Same(float[] a, float[] b) => a.Length == b.Length && a.SequenceEqual(b);

    static bool Same((float X, float Y, float Z) a, float[] b, int at) =>
        a.X.Equals(b[at]) && a.Y.Equals(b[at + 1]) && a.Z.Equals(b[at + 2]);

    static bool Same((float X, float Y, float Z) a, (float X, float Y, float Z) b) =>
        a.X.Equals(b.X) && a.Y.Equals(b.Y) && a.Z.Equals(b.Z);

    /// <summary>Points in and a little around the domain (clamped outside), deterministic.</summary>
    static float[] Points(FieldMetadata info, int count, int seed)
    {
        var random = new Random(seed);
        var xyz = new float[3 * count];
        double[] lo = { info.BoundsMin.X, info.BoundsMin.Y, info.BoundsMin.Z };
        double[] hi = { info.BoundsMax.X, info.BoundsMax.Y, info.BoundsMax.Z };
        for (int i = 0; i < count; ++i)
            for (int a = 0; a < 3; ++a)
            {
                double span = hi[a] - lo[a];
                xyz[3 * i + a] = (float)(lo[a] - 0.1 * span + 1.2 * span * random.NextDouble());
            }
        return xyz;
    }

    static float[] SampleEach(this VelocitySource source, double t, float[] xyz)
    {
        var v = new float[xyz.Length];
        for (int i = 0; i < xyz.Length / 3; ++i)
        {
            var s = source.Sample(t, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
            v[3 * i] = s.X; v[3 * i + 1] = s.Y; v[3 * i + 2] = s.Z;
        }
        return v;
    }

    static float HalfToFloat(ushort h)
    {
        int sign = (h >> 15) != 0 ? -1 : 1, exponent = (h >> 10) & 0x1f, mantissa = h & 0x3ff;
        if (exponent == 0) return sign * mantissa * (float)Math.Pow(2, -24);
        if (exponent == 31) return mantissa == 0 ? sign * float.PositiveInfinity : float.NaN;
        return sign * (1 + mantissa / 1024f) * (float)Math.Pow(2, exponent - 15);
    }

    /// <summary>Runs `body(i)` on `threads` threads at once; rethrows the first failure.</summary>
    static void OnThreads(int threads, Action<int> body)
    {
        var errors = new Exception[threads];
        var start = new ManualResetEvent(false);
        var list = new List<Thread>();
        for (int i = 0; i < threads; ++i)
        {
            int index = i;
            var thread = new Thread(() =>
            {
                start.WaitOne();
                try { body(index); }
                catch (Exception e) { errors[index] = e; }
            });
            thread.Start();
            list.Add(thread);
        }
        start.Set();
        foreach (var thread in list) thread.Join();
        foreach (var e in errors)
            if (e != null) ExceptionDispatchInfo.Capture(e).Throw();  // as thrown on the worker
    }

    static int Main(string[] args)
    {
        if (args.Length < 2)
        {
            Console.WriteLine("usage: LoopfieldTests.exe ASSET TMP_DIR [HEADER_VERSION]");
            return 2;
        }
        assetPath = args[0];
        tmpDir = args[1];
        string headerVersion = args.Length > 2 ? args[2] : null;
        try
        {
            Library.Version.ToString();
        }
        catch (DllNotFoundException e)
        {
            Console.WriteLine($"csharp: FAILED, the native library is not found ({e.Message}); " +
                              "put the directory of libloopfield.so on LD_LIBRARY_PATH");
            return 1;
        }

        Section("versions", () => Versions(headerVersion));
        Section("golden assets", GoldenAssets);
        Section("open from path and from bytes", OpenFromPathAndBytes);
        Section("options", Options);
        Section("voxel centres and frames", VoxelCentres);
        Section("half frames", HalfFrames);
        Section("batches", Batches);
        Section("threads", Threads);
        Section("samplers", Samplers);
        Section("frame players", FramePlayers);
        Section("frame streams", FrameStreams);
        Section("periodicity", Periodicity);
        Section("errors", Errors);
        Section("disposal", Disposal);

        string mono = "";
        var monoRuntime = Type.GetType("Mono.Runtime");
        var displayName = monoRuntime?.GetMethod("GetDisplayName", BindingFlags.NonPublic | BindingFlags.Static);
        if (displayName != null) mono = ", mono " + displayName.Invoke(null, null);
        string library = "?";
        try { library = Library.Version.ToString(); } catch (Exception) { }
        Console.WriteLine($"csharp: {passed} checks passed, {failed} failed " +
                          $"(libloopfield {library}, bindings for header {Library.HeaderVersion}{mono})");
        return failed == 0 && passed > 0 ? 0 : 1;
    }

    // ---------------------------------------------------------------- tests

    static void Versions(string headerVersion)
    {
        if (headerVersion != null)
            Check(Library.HeaderVersion.ToString() == headerVersion,
                  $"Native.HeaderVersion is {Library.HeaderVersion}, capi/include/loopfield.h says {headerVersion}");
        Version v = Library.Version;
        Check(v.Major == Library.HeaderVersion.Major && v.Minor >= Library.HeaderVersion.Minor,
              $"library {v} cannot serve header {Library.HeaderVersion}");
        Check(Library.ResultName(ResultCode.Ok) == "LF_OK", "lf_result_string(0)");
        Check(Library.ResultName(ResultCode.Io) == "LF_ERROR_IO", "lf_result_string(LF_ERROR_IO)");
        Check(Library.ResultName(ResultCode.Internal) == "LF_ERROR_INTERNAL", "lf_result_string(LF_ERROR_INTERNAL)");
        foreach (ResultCode code in Enum.GetValues(typeof(ResultCode)))
            Check(Library.ResultName(code) != "LF_ERROR_UNKNOWN", $"ResultCode.{code} is known to the library");
        Check(Library.ResultName((ResultCode)9999) == "LF_ERROR_UNKNOWN", "an unknown result's name");
        unsafe
        {
            // The C layout on 64-bit targets; the library refuses a size it does not know.
            Check(sizeof(Native.LfFieldOptions) == 32, $"sizeof(lf_field_options) {sizeof(Native.LfFieldOptions)}");
            Check(sizeof(Native.LfFieldInfo) == 168, $"sizeof(lf_field_info) {sizeof(Native.LfFieldInfo)}");
            Check(Marshal.SizeOf(typeof(Native.LfFieldInfo)) == 168, "Marshal.SizeOf(lf_field_info)");
        }
        FieldOptions defaults = FieldOptions.Defaults();
        Check(defaults.Border == Border.Clamp, "default border is clamp");
        Check(defaults.CacheBytes == 64ul << 20, $"default cache is 64 MiB, not {defaults.CacheBytes}");
        Check(defaults.DecodeThreads == 1, $"default decode threads 1, not {defaults.DecodeThreads}");
    }

    static readonly Grid goldenGrid = new Grid(10, 7, 5, -1.0, 2.0, 0.25, 0.5);

    static void GoldenAssets()
    {
        string dir = Path.GetDirectoryName(Path.GetFullPath(assetPath));
        var files = new[] { ("turbulent_v1_0.lfld", "1.0 golden"), ("turbulent_v1_1.lfld", "1.1 golden"),
                            ("turbulent_v1_2.lfld", "1.2 golden"), ("smooth_v1_3.lfld", "1.3 golden") };
        foreach (var entry in files)
        {
            var (file, format) = entry;
            string path = Path.Combine(dir, file);
            using (var field = Field.Open(path))
            {
                FieldMetadata info = field.Info;
                Check(info.Grid == goldenGrid, $"{file}: grid {info.Grid}");
                Check(info.FrameCount == 7, $"{file}: K = {info.FrameCount}");
                Check(info.Fps == 30, $"{file}: fps {info.Fps}");
                Check(info.Codec == Codec.Pred, $"{file}: codec {info.Codec}");
                Check(info.MaxRelError > 0 && info.MaxRelError <= 0.01, $"{file}: max rel. error {info.MaxRelError}");
                Check(info.MaxSpeed > 0, $"{file}: max speed {info.MaxSpeed}");
                Check(info.AssetBytes == (ulong)new FileInfo(path).Length, $"{file}: asset bytes {info.AssetBytes}");
                Check(info.DenseBytes == 7ul * 350 * 12, $"{file}: dense bytes {info.DenseBytes}");
                Check(info.Border == Border.Clamp, $"{file}: border {info.Border}");
                Check(info.BoundsMin.Equals((-1.0, 2.0, 0.25)), $"{file}: bounds min {info.BoundsMin}");
                Check(info.BoundsMax.Equals((4.0, 5.5, 2.75)), $"{file}: bounds max {info.BoundsMax}");
                string provenance = field.Provenance;
                Check(provenance.TrimStart().StartsWith("{") && provenance.Contains(format),
                      $"{file}: provenance names \"{format}\": {provenance.Substring(0, Math.Min(200, provenance.Length))}");
                float[] last = field.DecodeFrame(6);
                Check(last.Length == 3 * 350 && last.All(x => !float.IsNaN(x) && Math.Abs(x) <= info.MaxSpeed * 1.01),
                      $"{file}: frame 6 decodes within the max speed");
            }
        }
    }

    static void OpenFromPathAndBytes()
    {
        byte[] bytes = File.ReadAllBytes(assetPath);
        using (var fromPath = Field.Open(assetPath))
        using (var fromBytes = Field.FromBytes(bytes))
        using (var fromSpan = Field.FromBytes(new ReadOnlySpan<byte>(bytes)))
        {
            foreach (var entry in new[] { ("bytes", fromBytes), ("span", fromSpan) })
            {
                var (name, other) = entry;
                FieldMetadata a = fromPath.Info, b = other.Info;
                Check(a.FrameCount == b.FrameCount && a.Fps == b.Fps && a.Grid == b.Grid && a.BoundsMin.Equals(b.BoundsMin) &&
                      a.BoundsMax.Equals(b.BoundsMax) && a.Codec == b.Codec && a.Tolerance == b.Tolerance &&
                      a.MaxSpeed == b.MaxSpeed && a.MaxRelError == b.MaxRelError && a.AssetBytes == b.AssetBytes &&
                      a.DenseBytes == b.DenseBytes && a.Border == b.Border,
                      $"info from path and from {name}: {a} / {b}");
                Check(fromPath.Provenance == other.Provenance, $"provenance from path and from {name}");
                float[] xyz = Points(a, 200, 1);
                foreach (double t in new[] { 0.0, 1.5, 3.37, 6.99, -2.25 })
                    Check(Same(fromPath.SampleEach(t, xyz), other.SampleEach(t, xyz)), $"samples from path and from {name}, t = {t}");
                for (int k = 0; k < a.FrameCount; ++k)
                    Check(Same(fromPath.DecodeFrame(k), other.DecodeFrame(k)), $"frame {k} from path and from {name}");
            }
            Check(fromPath.GetAssetBytes().SequenceEqual(bytes), "GetAssetBytes() is the file's bytes");
            Check(fromBytes.GetAssetBytes().SequenceEqual(bytes), "GetAssetBytes() of a field from bytes");

            // Save, reopen: the same bytes.
            string saved = Path.Combine(tmpDir, "csharp_saved.lfld");
            File.Delete(saved);
            fromBytes.Save(saved);
            Check(File.ReadAllBytes(saved).SequenceEqual(bytes), "Save() writes the asset's bytes");
            using (var reopened = Field.Open(saved))
                Check(Same(reopened.DecodeFrame(3), fromPath.DecodeFrame(3)), "a saved field reopens");

            // Borrowed unmanaged memory (AllocHGlobal is 8-byte aligned).
            IntPtr memory = Marshal.AllocHGlobal(bytes.Length);
            try
            {
                Marshal.Copy(bytes, 0, memory, bytes.Length);
                unsafe
                {
                    using (var borrowed = Field.FromMemory((void*)memory, bytes.Length, BufferMode.Borrow))
                        Check(Same(borrowed.DecodeFrame(2), fromPath.DecodeFrame(2)), "a field on borrowed memory");
                }
            }
            finally
            {
                Marshal.FreeHGlobal(memory);
            }

            // Share: a second reference, disposed on its own.
            Field shared = fromPath.Share();
            Check(shared.Info == fromPath.Info && Same(shared.DecodeFrame(1), fromPath.DecodeFrame(1)), "Share() samples the same field");
            shared.Dispose();
            Check(shared.IsDisposed && !fromPath.IsDisposed, "disposing a shared Field leaves the other");
            Check(fromPath.DecodeFrame(1).Length == 1050, "the original works after its share is disposed");
        }
    }

    static void Options()
    {
        var outside = (X: -50f, Y: 3f, Z: 1f);
        using (var clamp = Field.Open(assetPath))
        using (var zero = Field.Open(assetPath, new FieldOptions { Border = Border.Zero }))
        using (var smallCache = Field.Open(assetPath, new FieldOptions { CacheBytes = 1 << 16 }))
        {
            Check(zero.Info.Border == Border.Zero, "Border = Zero is reported by the info");
            var c = clamp.Sample(2.5, outside.X, outside.Y, outside.Z);
            var z = zero.Sample(2.5, outside.X, outside.Y, outside.Z);
            Check(c.X != 0 || c.Y != 0 || c.Z != 0, "clamp: nonzero outside");
            Check(z.X == 0 && z.Y == 0 && z.Z == 0, $"zero border: {z} outside");
            float[] xyz = Points(clamp.Info, 300, 2);
            Check(Same(clamp.SampleEach(4.2, xyz), smallCache.SampleEach(4.2, xyz)), "a small cache samples the same");
            using (var allCores = Field.Open(assetPath, new FieldOptions { DecodeThreads = 0 }))
                for (int k = 0; k < clamp.FrameCount; ++k)
                    Check(Same(allCores.DecodeFrame(k), clamp.DecodeFrame(k)), $"frame {k} decoded on all cores");
            // Null options are the defaults.
            using (var nullOptions = Field.FromBytes(File.ReadAllBytes(assetPath), null))
                Check(nullOptions.Info.Border == Border.Clamp, "null options: clamp");
        }
    }

    static void VoxelCentres()
    {
        using (var field = Field.Open(assetPath))
        {
            Grid g = field.Grid;
            // Exact at voxel centres and integer t, except on the last layer of each axis: there the
            // library interpolates the last cell at weight 1 (a + (b - a) * 1 is not b in float), so
            // those are only within a few ulps (see the report of issue 17).
            Func<long, bool> lastLayer = v =>
                v % g.Nx == g.Nx - 1 || (v / g.Nx) % g.Ny == g.Ny - 1 || v / ((long)g.Nx * g.Ny) == g.Nz - 1;
            int mismatches = 0, farOnLastLayer = 0, linear = 0;
            float[] centres = new float[3 * g.VoxelCount];
            for (int k = 0; k < g.Nz; ++k)
                for (int j = 0; j < g.Ny; ++j)
                    for (int i = 0; i < g.Nx; ++i)
                    {
                        var c = g.VoxelCentre(i, j, k);
                        long at = 3 * g.VoxelIndex(i, j, k);
                        centres[at] = (float)c.X; centres[at + 1] = (float)c.Y; centres[at + 2] = (float)c.Z;
                    }
            float[] batch = new float[centres.Length];
            double tolerance = 1e-6 * field.Info.MaxSpeed;
            Func<float, double, bool> near = (a, b) => Math.Abs(a - b) <= tolerance;
            for (int f = 0; f < field.FrameCount; ++f)
            {
                float[] frame = field.DecodeFrame(f);
                float[] next = field.DecodeFrame((f + 1) % field.FrameCount);
                field.SampleBatch(f, centres, batch);
                int batchMismatches = 0;
                for (long v = 0; v < g.VoxelCount; ++v)
                {
                    int a = (int)(3 * v);
                    var s = field.Sample(f, centres[a], centres[a + 1], centres[a + 2]);
                    if (!Same(s, batch, a)) ++batchMismatches;
                    if (!lastLayer(v))
                    {
                        if (!Same(s, frame, a)) ++mismatches;
                    }
                    else if (!near(s.X, frame[a]) || !near(s.Y, frame[a + 1]) || !near(s.Z, frame[a + 2])) ++farOnLastLayer;
                    // Halfway in time: the mean of the two frames (linear in time).
                    var h = field.Sample(f + 0.5, centres[a], centres[a + 1], centres[a + 2]);
                    if (!near(h.X, 0.5 * (frame[a] + next[a])) || !near(h.Y, 0.5 * (frame[a + 1] + next[a + 1])) ||
                        !near(h.Z, 0.5 * (frame[a + 2] + next[a + 2]))) ++linear;
                }
                Check(batchMismatches == 0, $"t = {f}: {batchMismatches} batch samples at voxel centres differ from single samples");
            }
            Check(mismatches == 0, $"{mismatches} samples at inner voxel centres at integer t differ from decode_frame");
            Check(farOnLastLayer == 0, $"{farOnLastLayer} samples at last-layer voxel centres are not within {tolerance} of decode_frame");
            Check(linear == 0, $"{linear} samples at t + 1/2 are not the mean of frames t and t + 1");

            // Span and pointer overloads of decode_frame write the same.
            var span = new float[g.FloatsPerFrame + 6];
            field.DecodeFrame(4, new Span<float>(span, 3, (int)g.FloatsPerFrame));
            Check(span.Skip(3).Take((int)g.FloatsPerFrame).SequenceEqual(field.DecodeFrame(4)) && span[0] == 0 && span[span.Length - 1] == 0,
                  "DecodeFrame into a span writes only the span");
        }
    }

    static void HalfFrames()
    {
        using (var field = Field.Open(assetPath))
        {
            for (int k = 0; k < field.FrameCount; ++k)
            {
                float[] full = field.DecodeFrame(k);
                ushort[] half = field.DecodeFrameHalf(k);
                Check(half.Length == full.Length, "a half frame holds 3 values per voxel");
                int bad = 0;
                for (int i = 0; i < full.Length; ++i)
                {
                    float h = HalfToFloat(half[i]);
                    // Round to nearest: half an ulp of float16 (11 significant bits), or of its subnormals.
                    if (!(Math.Abs(h - full[i]) <= Math.Abs(full[i]) * Math.Pow(2, -11) + Math.Pow(2, -25))) ++bad;
                }
                Check(bad == 0, $"frame {k}: {bad} half values are not the float frame rounded");
                var span = new ushort[half.Length];
                field.DecodeFrameHalf(k, new Span<ushort>(span));
                Check(span.SequenceEqual(half), $"frame {k}: half into a span");
            }
        }
    }

    static void Batches()
    {
        using (var field = Field.Open(assetPath))
        {
            float[] xyz = Points(field.Info, 1000, 3);
            foreach (double t in new[] { 0.0, 3.37, 5.0, 6.75, 1e6 + 0.25 })
            {
                float[] each = field.SampleEach(t, xyz);
                var batch = new float[xyz.Length];
                field.SampleBatch(t, xyz, batch);
                Check(Same(each, batch), $"a batch equals point-by-point samples, t = {t}");
                // Spans over parts of larger arrays.
                var bigger = new float[xyz.Length + 9];
                field.SampleBatch(t, new ReadOnlySpan<float>(xyz, 30, 300), new Span<float>(bigger, 9, 300));
                Check(bigger.Skip(9).Take(300).SequenceEqual(batch.Skip(30).Take(300)) && bigger.Take(9).All(x => x == 0),
                      $"a batch over spans, t = {t}");
                var one = new float[3];
                field.Sample(t, new[] { xyz[0], xyz[1], xyz[2] }, one);
                Check(one[0] == batch[0] && one[1] == batch[1] && one[2] == batch[2], "Sample(float[], float[])");
            }
            // A non-finite point in a batch gives NaN there, the others as before.
            var withNaN = (float[])xyz.Clone();
            withNaN[3 * 5 + 1] = float.NaN;
            withNaN[3 * 9 + 2] = float.PositiveInfinity;
            var outNaN = new float[xyz.Length];
            var outRef = new float[xyz.Length];
            field.SampleBatch(2.0, withNaN, outNaN);
            field.SampleBatch(2.0, xyz, outRef);
            bool nanWhereExpected = true, restSame = true;
            for (int i = 0; i < xyz.Length / 3; ++i)
                for (int a = 0; a < 3; ++a)
                {
                    bool expectNaN = i == 5 || i == 9;
                    if (expectNaN && !float.IsNaN(outNaN[3 * i + a])) nanWhereExpected = false;
                    if (!expectNaN && !outNaN[3 * i + a].Equals(outRef[3 * i + a])) restSame = false;
                }
            Check(nanWhereExpected, "a non-finite point in a batch gives NaN");
            Check(restSame, "the other points of that batch are as without it");
            field.SampleBatch(1.0, new float[0], new float[0]);
            Check(true, "an empty batch");
        }
    }

    static void Threads()
    {
        using (var field = Field.Open(assetPath))
        {
            float[] xyz = Points(field.Info, 4000, 4);
            double[] times = { 0.0, 1.25, 3.37, 6.5 };
            var reference = times.Select(t => { var v = new float[xyz.Length]; field.SampleBatch(t, xyz, v); return v; }).ToArray();
            var results = new bool[4];
            OnThreads(4, thread =>
            {
                bool ok = true;
                var v = new float[xyz.Length];
                for (int round = 0; round < 25; ++round)
                {
                    int which = (thread + round) % times.Length;
                    field.SampleBatch(times[which], xyz, v);
                    if (!Same(v, reference[which])) ok = false;
                }
                // Each thread its quarter, point by point.
                int quarter = xyz.Length / 12;
                for (int i = thread * quarter; i < (thread + 1) * quarter; ++i)
                {
                    var s = field.Sample(times[1], xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
                    if (!Same(s, reference[1], 3 * i)) ok = false;
                }
                results[thread] = ok;
            });
            for (int i = 0; i < 4; ++i) Check(results[i], $"thread {i}: batches on 4 threads equal one thread's");
        }
    }

    static void Samplers()
    {
        using (var field = Field.Open(assetPath))
        {
            float[] xyz = Points(field.Info, 2000, 5);
            double[] times = { 0.0, 2.5, 4.1, -3.3 };
            var reference = times.Select(t => { var v = new float[xyz.Length]; field.SampleBatch(t, xyz, v); return v; }).ToArray();
            var results = new bool[4];
            OnThreads(4, thread =>
            {
                bool ok = true;
                using (Sampler sampler = field.CreateSampler())
                {
                    var v = new float[xyz.Length];
                    for (int round = 0; round < 10; ++round)
                    {
                        int which = (thread + round) % times.Length;
                        sampler.SampleBatch(times[which], xyz, v);
                        if (!Same(v, reference[which])) ok = false;
                    }
                    for (int i = 0; i < xyz.Length / 3; i += 7)
                        if (!Same(sampler.Sample(times[2], xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]), reference[2], 3 * i)) ok = false;
                }
                results[thread] = ok;
            });
            for (int i = 0; i < 4; ++i) Check(results[i], $"thread {i}: its own Sampler equals lf_sample / lf_sample_batch");

            using (Sampler zero = field.CreateSampler(new FieldOptions { Border = Border.Zero }))
            using (Sampler own = field.CreateSampler(null))
            {
                var z = zero.Sample(1.0, -50f, 3f, 1f);
                var c = own.Sample(1.0, -50f, 3f, 1f);
                Check(z.X == 0 && z.Y == 0 && z.Z == 0, "a Sampler with Border = Zero: zero outside");
                Check(Same(c, field.Sample(1.0, -50f, 3f, 1f)), "a Sampler with null options samples as its field");
                Check(own.Info == field.Info, "a Sampler's Info is its field's");
                Throws<LoopfieldException>("Sampler: a NaN point", () => own.Sample(1.0, 0f, float.NaN, 1f),
                                                   x => x.Code == ResultCode.InvalidArgument);
                Throws<ArgumentException>("Sampler: a too-small output", () => own.SampleBatch(0, xyz, new float[3]));
            }

            // The sampler keeps its field alive.
            var second = Field.Open(assetPath);
            Sampler orphan = second.CreateSampler();
            second.Dispose();
            Check(Same(orphan.Sample(2.5, 1f, 3f, 1f), field.Sample(2.5, 1f, 3f, 1f)), "a Sampler outlives its disposed Field");
            orphan.Dispose();
            orphan.Dispose();
            Throws<ObjectDisposedException>("a disposed Sampler", () => orphan.Sample(2.5, 1f, 3f, 1f));
            Throws<ObjectDisposedException>("a disposed Sampler's batch", () => orphan.SampleBatch(2.5, xyz, new float[xyz.Length]));
            Throws<ObjectDisposedException>("CreateSampler on a disposed Field", () => second.CreateSampler());
        }
    }

    static void Periodicity()
    {
        using (var field = Field.Open(assetPath))
        {
            int K = field.FrameCount;
            float[] xyz = Points(field.Info, 500, 6);
            foreach (double t in new[] { 0.0, 2.25, 3.0, 6.5 })
            {
                float[] at = field.SampleEach(t, xyz);
                foreach (double shift in new double[] { K, -K, 100 * K })
                    Check(Same(at, field.SampleEach(t + shift, xyz)), $"sample(t) == sample(t + {shift}), t = {t}");
            }
            // t not exactly representable: t + K rounds differently, equal within float noise.
            float[] a = field.SampleEach(2.3, xyz), b = field.SampleEach(2.3 + K, xyz);
            double worst = a.Zip(b, (x, y) => Math.Abs(x - y)).Max();
            Check(worst <= 1e-5 * field.Info.MaxSpeed, $"sample(2.3) ~ sample(2.3 + K): {worst}");
            // The seam: K - 1/2 is halfway from frame K - 1 back to frame 0.
            float[] last = field.DecodeFrame(K - 1), first = field.DecodeFrame(0);
            Grid g = field.Grid;
            var c = g.VoxelCentre(3, 2, 1);
            var s = field.Sample(K - 0.5, (float)c.X, (float)c.Y, (float)c.Z);
            int v = (int)(3 * g.VoxelIndex(3, 2, 1));
            Check(Math.Abs(s.X - 0.5 * (last[v] + first[v])) <= 1e-6 * field.Info.MaxSpeed, "t = K - 1/2 blends frames K - 1 and 0");
        }
    }

    static void Errors()
    {
        byte[] bytes = File.ReadAllBytes(assetPath);
        string missing = Path.Combine(tmpDir, "no such file.lfld");
        var io = Throws<LoopfieldIOException>("a missing file", () => Field.Open(missing),
            e => e.Code == ResultCode.Io && e.NativeMessage.Length > 0 && e.Message.StartsWith("LF_ERROR_IO"));
        Check(io is IOException && io is ILoopfieldError, "LoopfieldIOException is an IOException and an ILoopfieldError");
        Check(Library.LastError.Length > 0, "lf_last_error() holds the failure's message");
        Throws<LoopfieldIOException>("a directory", () => Field.Open(tmpDir));
        using (Field.Open(assetPath)) Check(Library.LastError == "", "lf_last_error() is empty after a success");

        var truncated = bytes.Take(bytes.Length / 2).ToArray();
        Throws<LoopfieldInvalidAssetException>("truncated bytes", () => Field.FromBytes(truncated),
            e => e.Code == ResultCode.InvalidAsset && e.NativeMessage.Length > 0 && e is LoopfieldException);
        Throws<LoopfieldInvalidAssetException>("one byte", () => Field.FromBytes(new byte[] { 0x4c }));
        Throws<LoopfieldInvalidAssetException>("not an asset", () => Field.FromBytes(Enumerable.Repeat((byte)'x', 4096).ToArray()));
        var corrupt = (byte[])bytes.Clone();
        corrupt[100] ^= 0x5a;  // inside the header: its checksum no longer matches
        Throws<LoopfieldInvalidAssetException>("a corrupt header", () => Field.FromBytes(corrupt));
        string truncatedFile = Path.Combine(tmpDir, "csharp_truncated.lfld");
        File.WriteAllBytes(truncatedFile, truncated);
        Throws<LoopfieldInvalidAssetException>("a truncated file", () => Field.Open(truncatedFile));

        Throws<ArgumentException>("an empty byte array", () => Field.FromBytes(new byte[0]),
            e => e.ParamName == "bytes" && !(e is ILoopfieldError));
        Throws<ArgumentException>("an empty span", () => Field.FromBytes(ReadOnlySpan<byte>.Empty));
        Throws<ArgumentNullException>("a null byte array", () => Field.FromBytes((byte[])null));
        Throws<ArgumentNullException>("a null path", () => Field.Open(null));
        Throws<ArgumentException>("an empty path", () => Field.Open(""));
        Throws<ArgumentException>("a path holding NUL", () => Field.Open("a\0b.lfld"));

        using (var field = Field.Open(assetPath))
        {
            Throws<LoopfieldException>("a NaN point", () => field.Sample(1.0, 0f, float.NaN, 1f),
                e => e.Code == ResultCode.InvalidArgument && e.NativeMessage.Contains("xyz[1]") && e.NativeMessage.Contains("nan"));
            Throws<LoopfieldException>("an infinite point", () => field.Sample(1.0, float.NegativeInfinity, 3f, 1f),
                e => e.Code == ResultCode.InvalidArgument);
            Throws<LoopfieldException>("a NaN time", () => field.Sample(double.NaN, 0f, 3f, 1f),
                e => e.Code == ResultCode.InvalidArgument);
            Throws<LoopfieldException>("an infinite time in a batch", () => field.SampleBatch(double.PositiveInfinity, new float[6], new float[6]),
                e => e.Code == ResultCode.InvalidArgument);

            float[] xyz = Points(field.Info, 10, 7);
            Throws<ArgumentException>("a too-small batch output", () => field.SampleBatch(0, xyz, new float[xyz.Length - 1]),
                e => e.ParamName == "velocities");
            Throws<ArgumentException>("points not a multiple of 3", () => field.SampleBatch(0, new float[7], new float[9]),
                e => e.ParamName == "xyz");
            Throws<ArgumentException>("a too-small point output", () => field.Sample(0, new float[3], new float[2]));
            Throws<ArgumentException>("a point of 2 floats", () => field.Sample(0, new float[2], new float[3]));
            Throws<ArgumentNullException>("a null batch", () => field.SampleBatch(0, null, new float[3]));
            Throws<ArgumentOutOfRangeException>("a negative count", () => { unsafe { field.SampleBatch(0, (float*)null, -1, null); } });

            Throws<LoopfieldException>("a too-small frame array", () => field.DecodeFrame(0, new float[1049]),
                e => e.Code == ResultCode.BufferTooSmall);
            Throws<LoopfieldException>("an empty frame array", () => field.DecodeFrame(0, new float[0]),
                e => e.Code == ResultCode.BufferTooSmall);
            Throws<LoopfieldException>("a too-small half frame array", () => field.DecodeFrameHalf(0, new ushort[10]),
                e => e.Code == ResultCode.BufferTooSmall);
            Throws<LoopfieldException>("frame K", () => field.DecodeFrame(7), e => e.Code == ResultCode.OutOfRange);
            Throws<LoopfieldException>("frame -1", () => field.DecodeFrameHalf(-1), e => e.Code == ResultCode.OutOfRange);

            Throws<LoopfieldIOException>("saving into a missing directory",
                () => field.Save(Path.Combine(tmpDir, "no such dir", "x.lfld")));
            // Every failure is an ILoopfieldError.
            try { field.DecodeFrame(99); }
            catch (Exception e) when (e is ILoopfieldError le) { Check(le.Code == ResultCode.OutOfRange, "catch by ILoopfieldError"); }
        }
    }

    static void FramePlayers()
    {
        FramePlayer player;
        using (var field = Field.Open(assetPath))
        using (var allCores = Field.Open(assetPath, new FieldOptions { DecodeThreads = 0 }))
        {
            int K = field.FrameCount;
            using (var threaded = allCores.CreatePlayer())
                for (int i = 0; i < 2 * K; ++i)  // twice round the loop, then backwards
                {
                    int k = i < K ? i : 2 * K - 1 - i;
                    Check(Same(threaded.DecodeFrame(k), field.DecodeFrame(k)), $"a player on all cores decodes frame {k} as the field");
                }
            player = field.CreatePlayer();
            var span = new float[field.Grid.FloatsPerFrame + 2];
            player.DecodeFrame(3, new Span<float>(span, 1, (int)field.Grid.FloatsPerFrame));
            Check(span.Skip(1).Take((int)field.Grid.FloatsPerFrame).SequenceEqual(field.DecodeFrame(3)) && span[0] == 0,
                  "a player decodes into a span");
            Check(player.DecodeFrameHalf(4).SequenceEqual(field.DecodeFrameHalf(4)), "a player's half frames are the field's");
            Throws<LoopfieldException>("a player's frame K", () => player.DecodeFrame(K), e => e.Code == ResultCode.OutOfRange);
            Throws<LoopfieldException>("a too-small player frame", () => player.DecodeFrame(0, new float[10]),
                e => e.Code == ResultCode.BufferTooSmall);
            Throws<ArgumentNullException>("a null player frame", () => player.DecodeFrame(0, (float[])null));
        }
        float[] afterFieldDisposed = player.DecodeFrame(5);  // the player keeps the native field alive
        using (var field = Field.Open(assetPath))
            Check(Same(afterFieldDisposed, field.DecodeFrame(5)), "a player outlives its Field");
        player.Dispose();
        player.Dispose();
        Check(player.IsDisposed, "a player's IsDisposed");
        Throws<ObjectDisposedException>("a player's DecodeFrame after Dispose", () => player.DecodeFrame(0));
    }

    // What LoopfieldTexture3D uploads: the frame the time shows, decoded once when it changes, as RGBA.
    static void FrameStreams()
    {
        using (var field = Field.Open(assetPath))
        using (var stream = new FrameStream(field))
        {
            int K = field.FrameCount;
            double dt = 1.0 / field.Fps;
            Check(stream.Frame == -1, "a new stream holds no frame");
            Check(stream.FrameAt(0) == 0 && stream.FrameAt(2.5 * dt) == 2 && stream.FrameAt((K + 3.25) * dt) == 3,
                  "the frame at a time: floor(seconds * fps) mod K");
            Check(stream.FrameAt(-0.5 * dt) == K - 1 && stream.FrameAt(-(K + 1.5) * dt) == K - 2, "negative times loop too");
            Check(stream.Advance(2.5 * dt) && stream.Frame == 2, "the first advance decodes");
            Check(!stream.Advance(2.9 * dt), "the same frame is not decoded again");
            float[] frame = field.DecodeFrame(2);
            bool same = stream.Rgba.Length == frame.Length / 3 * 4;
            for (int v = 0; same && v < frame.Length / 3; ++v)
            {
                float x = frame[3 * v], y = frame[3 * v + 1], z = frame[3 * v + 2];
                same = stream.Rgba[4 * v] == x && stream.Rgba[4 * v + 1] == y && stream.Rgba[4 * v + 2] == z &&
                       stream.Rgba[4 * v + 3] == (float)Math.Sqrt(x * x + y * y + z * z);
            }
            Check(same, "RGBA holds the frame's velocity and its length");
            for (int k = 3; k < 3 + 2 * K; ++k)
                Check(stream.Advance(k * dt) && stream.Frame == k % K, $"playing on, frame {k % K}");
            Check(stream.Rgba.Take(4).SequenceEqual(new[] { field.DecodeFrame((2 + 2 * K) % K)[0], field.DecodeFrame((2 + 2 * K) % K)[1],
                                                           field.DecodeFrame((2 + 2 * K) % K)[2], stream.Rgba[3] }),
                  "twice round the loop, the player still gives the field's frames");
            stream.TimeScale = 0.5;
            stream.Phase = 1;
            Check(stream.FrameAt(4 * dt) == 3, "time scale and phase: floor(4 * 0.5 + 1)");
            Throws<ArgumentOutOfRangeException>("a time that is not finite", () => stream.FrameAt(double.NaN));
        }
        Throws<ArgumentNullException>("a stream of no field", () => new FrameStream(null));
    }

    static void Disposal()
    {
        var field = Field.Open(assetPath);
        FieldMetadata info = field.Info;
        field.Dispose();
        field.Dispose();  // twice is fine
        Check(field.IsDisposed, "IsDisposed");
        Check(field.Info == info && field.FrameCount == 7, "Info stays readable after Dispose");
        Throws<ObjectDisposedException>("Sample after Dispose", () => field.Sample(1, 0f, 3f, 1f));
        Throws<ObjectDisposedException>("SampleBatch after Dispose", () => field.SampleBatch(1, new float[3], new float[3]));
        Throws<ObjectDisposedException>("DecodeFrame after Dispose", () => field.DecodeFrame(0));
        Throws<ObjectDisposedException>("DecodeFrameHalf after Dispose", () => field.DecodeFrameHalf(0));
        Throws<ObjectDisposedException>("Provenance after Dispose", () => { var _ = field.Provenance; });
        Throws<ObjectDisposedException>("GetAssetBytes after Dispose", () => field.GetAssetBytes());
        Throws<ObjectDisposedException>("Save after Dispose", () => field.Save(Path.Combine(tmpDir, "x.lfld")));
        Throws<ObjectDisposedException>("Share after Dispose", () => field.Share());
        Throws<ObjectDisposedException>("raw call on a disposed handle", () =>
        {
            unsafe
            {
                Native.LfFieldInfo raw;
                Native.lf_field_get_info(field.Handle, &raw);
            }
        });

        // Fields never disposed are released by the finaliser (SafeHandle).
        byte[] bytes = File.ReadAllBytes(assetPath);
        for (int i = 0; i < 64; ++i) Field.FromBytes(bytes).Sample(i, 0f, 3f, 1f);
        GC.Collect();
        GC.WaitForPendingFinalizers();
        GC.Collect();
        Check(true, "finalisers release undisposed fields");
    }
}
