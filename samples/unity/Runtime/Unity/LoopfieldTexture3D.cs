// loopfield for Unity — the loop streamed into a Texture3D, for VFX Graph's vector field block and
// shaders: each Update decodes the frame the game's time shows (through a FrameStream, so a frame in
// order costs little more than itself) and uploads it when it changed.
using System.IO;
using UnityEngine;

namespace Loopfield
{
    /// <summary>
    /// Keeps `Texture` (RGBA float, the velocity in RGB and its length in A, the field's voxel grid)
    /// on the loop's current frame, and sets it on `material` under `textureProperty` (and, if
    /// `globalProperty` is not empty, as a global shader texture). Time is the game's running time,
    /// scaled by `timeScale` and offset by `phase` frames; it loops by itself.
    /// </summary>
    [DisallowMultipleComponent]
    [AddComponentMenu("Effects/Loopfield Texture3D")]
    public sealed class LoopfieldTexture3D : MonoBehaviour
    {
        [Tooltip("The baked .lfld asset, renamed to .bytes (a TextAsset): works on every platform")]
        public TextAsset asset;

        [Tooltip("Used when Asset is empty: a path relative to StreamingAssets (not on Android or WebGL)")]
        public string streamingAssetPath = "plume.lfld";

        [Tooltip("Multiplies the game's time: 0.5 plays the loop at half speed")]
        public float timeScale = 1f;

        [Tooltip("Added to the time, in frames: offsets this texture in the loop")]
        public float phase;

        [Tooltip("A material to give the texture to (optional)")]
        public Material material;

        [Tooltip("The material's texture property")]
        public string textureProperty = "_VelocityField";

        [Tooltip("Also a global shader texture of this name, when not empty")]
        public string globalProperty = "";

        Field field;
        FrameStream stream;

        /// <summary>The velocity texture while enabled, else null.</summary>
        public Texture3D Texture { get; private set; }

        void OnEnable()
        {
            try
            {
                field = asset != null
                    ? LoopfieldUnity.OpenField(asset)
                    : Field.Open(Path.Combine(Application.streamingAssetsPath, streamingAssetPath));
                stream = new FrameStream(field) { TimeScale = timeScale, Phase = phase };
            }
            catch (System.Exception e)  // a missing or invalid asset, or no native library (DllNotFoundException)
            {
                Debug.LogException(e, this);
                Close();
                enabled = false;
                return;
            }
            Grid g = field.Grid;
            Texture = new Texture3D(g.Nx, g.Ny, g.Nz, TextureFormat.RGBAFloat, false) { wrapMode = TextureWrapMode.Clamp, name = name + " velocity" };
            Upload();
        }

        void Update()
        {
            if (stream == null) return;
            stream.TimeScale = timeScale;
            stream.Phase = phase;
            Upload();
        }

        void Upload()
        {
            if (!stream.Advance(Time.timeAsDouble)) return;
            Texture.SetPixelData(stream.Rgba, 0);
            Texture.Apply(false);
            if (material != null) material.SetTexture(textureProperty, Texture);
            if (!string.IsNullOrEmpty(globalProperty)) Shader.SetGlobalTexture(globalProperty, Texture);
        }

        void OnDisable() => Close();

        void Close()
        {
            stream?.Dispose();
            field?.Dispose();
            stream = null;
            field = null;
            if (Texture != null) Destroy(Texture);
            Texture = null;
        }
    }
}
