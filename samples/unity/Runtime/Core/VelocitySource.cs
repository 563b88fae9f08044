// loopfield for .NET — sampling, shared by Field (thread-safe) and Sampler (one thread at a time).
using System;
using System.Runtime.InteropServices;

namespace Loopfield
{
    /// <summary>
    /// Velocity at time t (frames, any finite value: taken modulo FrameCount) and world point
    /// (x, y, z): trilinear in space, linear in time. Points are 3 floats each (x, y, z), velocities
    /// likewise. Implemented by Field and Sampler.
    /// </summary>
    public abstract unsafe class VelocitySource
    {
        internal VelocitySource() { }  // Field and Sampler only

        /// <summary>What the field reports about itself.</summary>
        public abstract FieldMetadata Info { get; }

        internal abstract void ThrowIfDisposed();
        internal abstract ResultCode SampleNative(double t, float* xyz, float* velocity);
        internal abstract ResultCode SampleBatchNative(double t, float* xyz, ulong count, float* velocities);

        // Sampler wraps each call to detect concurrent use; Field needs nothing.
        internal virtual void Enter() => ThrowIfDisposed();
        internal virtual void Exit() { }

        // ------------------------------------------------------------ one point

        /// <summary>The velocity at one point. A non-finite t or coordinate throws a LoopfieldException
        /// with Code InvalidArgument.</summary>
        public (float X, float Y, float Z) Sample(double t, float x, float y, float z)
        {
            float* p = stackalloc float[3];
            float* v = stackalloc float[3];
            p[0] = x; p[1] = y; p[2] = z;
            Sample(t, p, v);
            return (v[0], v[1], v[2]);
        }

        /// <summary>xyz: 3 floats; velocity: room for 3.</summary>
        public void Sample(double t, float[] xyz, float[] velocity)
        {
            if (xyz == null) throw new ArgumentNullException(nameof(xyz));
            if (velocity == null) throw new ArgumentNullException(nameof(velocity));
            Sample(t, new ReadOnlySpan<float>(xyz), new Span<float>(velocity));
        }

        /// <summary>xyz: 3 floats; velocity: room for 3.</summary>
        public void Sample(double t, ReadOnlySpan<float> xyz, Span<float> velocity)
        {
            if (xyz.Length != 3) throw new ArgumentException($"holds {xyz.Length} floats, a point is 3", nameof(xyz));
            if (velocity.Length < 3)
                throw new ArgumentException($"holds {velocity.Length} floats, a velocity needs 3", nameof(velocity));
            fixed (float* p = &MemoryMarshal.GetReference(xyz))
            fixed (float* v = &MemoryMarshal.GetReference(velocity))
                Sample(t, p, v);
        }

        /// <summary>Unchecked memory: xyz points at 3 floats, velocity at room for 3.</summary>
        public void Sample(double t, float* xyz, float* velocity)
        {
            if (xyz == null) throw new ArgumentNullException(nameof(xyz));
            if (velocity == null) throw new ArgumentNullException(nameof(velocity));
            Enter();
            try { Native.Check(SampleNative(t, xyz, velocity)); }
            finally { Exit(); }
        }

        // ------------------------------------------------------------ batches

        /// <summary>
        /// xyz.Length / 3 points at one time t, one call into the library: velocities[3i .. 3i+2] for
        /// the point xyz[3i .. 3i+2]. xyz.Length must be a multiple of 3 and velocities at least as
        /// long. A non-finite point gives NaN (a non-finite t throws). No allocation.
        /// </summary>
        public void SampleBatch(double t, float[] xyz, float[] velocities)
        {
            if (xyz == null) throw new ArgumentNullException(nameof(xyz));
            if (velocities == null) throw new ArgumentNullException(nameof(velocities));
            SampleBatch(t, new ReadOnlySpan<float>(xyz), new Span<float>(velocities));
        }

        /// <summary>As SampleBatch(double, float[], float[]), on any memory a span covers.</summary>
        public void SampleBatch(double t, ReadOnlySpan<float> xyz, Span<float> velocities)
        {
            if (xyz.Length % 3 != 0)
                throw new ArgumentException($"holds {xyz.Length} floats, not a multiple of 3", nameof(xyz));
            if (velocities.Length < xyz.Length)
                throw new ArgumentException($"holds {velocities.Length} floats, {xyz.Length} needed", nameof(velocities));
            fixed (float* p = &MemoryMarshal.GetReference(xyz))
            fixed (float* v = &MemoryMarshal.GetReference(velocities))
                SampleBatch(t, p, xyz.Length / 3, v);
        }

        /// <summary>Unchecked memory: `count` points (3 * count floats at xyz), 3 * count floats of room at
        /// velocities (the library cannot check it).</summary>
        public void SampleBatch(double t, float* xyz, long count, float* velocities)
        {
            if (count < 0) throw new ArgumentOutOfRangeException(nameof(count), count, "a count is >= 0");
            Enter();
            try
            {
                if (count == 0) return;
                if (xyz == null) throw new ArgumentNullException(nameof(xyz));
                if (velocities == null) throw new ArgumentNullException(nameof(velocities));
                Native.Check(SampleBatchNative(t, xyz, (ulong)count, velocities));
            }
            finally { Exit(); }
        }
    }
}
