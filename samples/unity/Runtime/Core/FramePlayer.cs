// loopfield for .NET — playing a field's frames in order (lf_player), and the buffer forms every
// frame decode takes (arrays, spans, raw memory) over one native call.
using System;
using System.Runtime.InteropServices;
using System.Threading;

namespace Loopfield
{
    /// <summary>
    /// Decodes a field's frames for one consumer that asks for them mostly in order, e.g. a 3D
    /// texture streamed frame after frame (lf_player_create, Field.CreatePlayer). It keeps, per
    /// brick, what the frames still to come are predicted from, so each frame played in order
    /// decodes little more than itself (about log2(frames per group) frames of floats
    /// held: three for the default groups of 8). Any order gives
    /// the right frame, only slower: the values are Field.DecodeFrame's, bit for bit. NOT
    /// thread-safe: two calls at once on one player throw InvalidOperationException (a best-effort
    /// check, not a lock). It keeps its field alive: disposing the Field first is allowed.
    /// </summary>
    public sealed unsafe class FramePlayer : IDisposable
    {
        readonly PlayerHandle handle;
        readonly FieldMetadata info;
        int busy;

        internal FramePlayer(PlayerHandle handle, FieldMetadata info)
        {
            this.handle = handle;
            this.info = info;
        }

        public FieldMetadata Info => info;
        public PlayerHandle Handle => handle;
        public bool IsDisposed => handle.IsClosed;
        public void Dispose() => handle.Dispose();

        /// <summary>Frame k into output, as Field.DecodeFrame.</summary>
        public void DecodeFrame(int k, float[] output) => FrameOutput.Decode(k, output, Floats);
        public void DecodeFrame(int k, Span<float> output) => FrameOutput.Decode(k, output, Floats);
        public void DecodeFrame(int k, float* output, long floatCount) => FrameOutput.Decode(k, output, floatCount, Floats);
        public float[] DecodeFrame(int k) => FrameOutput.Decode(k, info, Floats);

        /// <summary>As DecodeFrame, as IEEE float16 bits (an RGB16F 3D texture).</summary>
        public void DecodeFrameHalf(int k, ushort[] output) => FrameOutput.Decode(k, output, Halves);
        public void DecodeFrameHalf(int k, Span<ushort> output) => FrameOutput.Decode(k, output, Halves);
        public void DecodeFrameHalf(int k, ushort* output, long halfCount) => FrameOutput.Decode(k, output, halfCount, Halves);
        public ushort[] DecodeFrameHalf(int k) => FrameOutput.Decode(k, info, Halves);

        ResultCode Floats(int k, float* output, ulong count)
        {
            Enter();
            try { return Native.lf_player_decode_frame(handle, k, output, count); }
            finally { Volatile.Write(ref busy, 0); }
        }

        ResultCode Halves(int k, ushort* output, ulong count)
        {
            Enter();
            try { return Native.lf_player_decode_frame_half(handle, k, output, count); }
            finally { Volatile.Write(ref busy, 0); }
        }

        void Enter()
        {
            if (handle.IsClosed) throw new ObjectDisposedException(nameof(FramePlayer), "the player has been disposed");
            if (Interlocked.Exchange(ref busy, 1) != 0)
                throw new InvalidOperationException(
                    "a FramePlayer was used by two threads at once: it is not thread-safe, create one per consumer");
        }

        public override string ToString() => IsDisposed ? "FramePlayer (disposed)" : "FramePlayer of a field: " + info;
    }

    /// <summary>The array, span and raw-memory forms of decoding frame k, over one native call.</summary>
    internal static unsafe class FrameOutput
    {
        internal delegate ResultCode FloatCall(int k, float* output, ulong count);
        internal delegate ResultCode HalfCall(int k, ushort* output, ulong count);

        internal static void Decode(int k, float[] output, FloatCall call)
        {
            if (output == null) throw new ArgumentNullException(nameof(output));
            Decode(k, new Span<float>(output), call);
        }

        internal static void Decode(int k, Span<float> output, FloatCall call)
        {
            float dummy;
            fixed (float* p = &MemoryMarshal.GetReference(output))
                Decode(k, output.Length == 0 ? &dummy : p, output.Length, call);
        }

        /// <summary>Unchecked memory of `count` floats (the library checks the count).</summary>
        internal static void Decode(int k, float* output, long count, FloatCall call)
        {
            if (output == null) throw new ArgumentNullException(nameof(output));
            if (count < 0) throw new ArgumentOutOfRangeException("floatCount", count, "a count is >= 0");
            Native.Check(call(k, output, (ulong)count));
        }

        internal static float[] Decode(int k, FieldMetadata info, FloatCall call)
        {
            var output = new float[ArrayLength(info)];
            Decode(k, output, call);
            return output;
        }

        internal static void Decode(int k, ushort[] output, HalfCall call)
        {
            if (output == null) throw new ArgumentNullException(nameof(output));
            Decode(k, new Span<ushort>(output), call);
        }

        internal static void Decode(int k, Span<ushort> output, HalfCall call)
        {
            ushort dummy;
            fixed (ushort* p = &MemoryMarshal.GetReference(output))
                Decode(k, output.Length == 0 ? &dummy : p, output.Length, call);
        }

        internal static void Decode(int k, ushort* output, long count, HalfCall call)
        {
            if (output == null) throw new ArgumentNullException(nameof(output));
            if (count < 0) throw new ArgumentOutOfRangeException("halfCount", count, "a count is >= 0");
            Native.Check(call(k, output, (ulong)count));
        }

        internal static ushort[] Decode(int k, FieldMetadata info, HalfCall call)
        {
            var output = new ushort[ArrayLength(info)];
            Decode(k, output, call);
            return output;
        }

        static int ArrayLength(FieldMetadata info)
        {
            long n = info.Grid.FloatsPerFrame;
            if (n > int.MaxValue) throw new NotSupportedException($"a frame holds {n} values, too many for an array");
            return (int)n;
        }
    }
}
