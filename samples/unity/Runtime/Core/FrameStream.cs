// loopfield for .NET — the loop's frames streamed to a 3D texture, one frame each time the loop
// reaches a new one, through a FramePlayer (frames in order decode for little more than themselves).
using System;

namespace Loopfield
{
    /// <summary>
    /// Which frame of the loop a time shows, and that frame decoded as RGBA floats (x fastest, then y,
    /// then z: a Texture3D's pixel order), the velocity in RGB and its length in A. Owns its player;
    /// one consumer, one thread.
    /// </summary>
    public sealed class FrameStream : IDisposable
    {
        readonly FramePlayer player;
        readonly float[] rgb;

        /// <summary>RGBA floats of the frame last decoded: 4 per voxel.</summary>
        public float[] Rgba { get; }
        /// <summary>The frame in Rgba (0 .. K-1), or -1 before the first Advance.</summary>
        public int Frame { get; private set; } = -1;
        /// <summary>Multiplies the time: 0.5 plays the loop at half speed.</summary>
        public double TimeScale { get; set; } = 1.0;
        /// <summary>Added to the time, in frames: offsets this stream in the loop.</summary>
        public double Phase { get; set; }
        public FieldMetadata Info => player.Info;

        public FrameStream(Field field)
        {
            if (field == null) throw new ArgumentNullException(nameof(field));
            player = field.CreatePlayer();
            long floats = field.Grid.FloatsPerFrame;
            if (floats / 3 * 4 > int.MaxValue)
                throw new ArgumentException($"a frame of {floats / 3} voxels is more than one float array holds", nameof(field));
            rgb = new float[floats];
            Rgba = new float[floats / 3 * 4];
        }

        /// <summary>The loop's frame at `seconds` of play: floor(seconds * Fps * TimeScale + Phase) mod K,
        /// for any finite time, negative included.</summary>
        public int FrameAt(double seconds)
        {
            double t = seconds * Info.Fps * TimeScale + Phase;
            if (double.IsNaN(t) || double.IsInfinity(t))
                throw new ArgumentOutOfRangeException(nameof(seconds), seconds, "the time must be finite");
            int K = Info.FrameCount;
            double k = Math.Floor(t) % K;
            return (int)(k < 0 ? k + K : k);
        }

        /// <summary>Decodes the frame `seconds` shows into Rgba if it is not the one there; true when it
        /// changed (upload the texture then).</summary>
        public bool Advance(double seconds)
        {
            int k = FrameAt(seconds);
            if (k == Frame) return false;
            player.DecodeFrame(k, rgb);
            for (int v = 0, n = rgb.Length / 3; v < n; ++v)
            {
                float x = rgb[3 * v], y = rgb[3 * v + 1], z = rgb[3 * v + 2];
                Rgba[4 * v] = x;
                Rgba[4 * v + 1] = y;
                Rgba[4 * v + 2] = z;
                Rgba[4 * v + 3] = (float)Math.Sqrt(x * x + y * y + z * z);
            }
            Frame = k;
            return true;
        }

        public void Dispose() => player.Dispose();
    }
}
