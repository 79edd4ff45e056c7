//! glTF materials as vitrum materials (docs/model.md §10.3): the
//! metallic-roughness model, KHR_materials_transmission, _ior, _volume and
//! _dispersion mapped onto Whitted's diffuse share, Phong highlight,
//! Fresnel glass and Beer–Lambert absorption; the base colour texture
//! decoded, linearised and multiplied by the base colour factor.

use std::collections::HashMap;
use std::io::Cursor;
use std::sync::Arc;

use glam::{DVec2, DVec3};

use super::data::{self, Location};
use super::{Asset, Notes, wide};
use crate::scene::texture::{MAX_TEXELS, Texture, TextureImage};
use crate::scene::{Absorption, Material, SceneError};

/// The glTF core's dielectric reflectance at normal incidence (ior 1.5).
const F0_CORE: f64 = 0.04;

/// The vitrum materials made so far, by glTF material (`None`: glTF's
/// default material), with the texture coordinate set each one reads.
#[derive(Default)]
pub struct Materials {
    made: HashMap<Option<usize>, (usize, Option<TexCoords>)>,
    /// Decoded images (sRGB bytes as in the file), by glTF image.
    images: HashMap<usize, Arc<TextureImage>>,
}

/// The Phong exponent for a roughness `r`: `alpha = r^2` and Walter's
/// `2 / alpha^2 - 2` for a Blinn–Phong lobe of that width, in [1, 10000].
pub fn phong_exponent(r: f64) -> f64 {
    let alpha = r * r;
    (2.0 / (alpha * alpha).max(1e-4) - 2.0).clamp(1.0, 10000.0)
}

/// The sRGB transfer curve undone (IEC 61966-2-1), `c` in [0, 1].
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A number the schema bounds to [0, 1].
fn unit(a: &Asset, path: &str, x: f32) -> Result<f64, SceneError> {
    let v = wide(x);
    if !(0.0..=1.0).contains(&v) {
        return Err(a.error(path, format!("must be in [0, 1], got {v}")));
    }
    Ok(v)
}

/// Which TEXCOORD set a material's base colour texture reads, and how
/// KHR_texture_transform moves it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TexCoords {
    pub set: u32,
    pub transform: UvTransform,
}

/// KHR_texture_transform (docs/model.md §10.3): in glTF's uv space (v
/// down the image), `uv' = offset + R(rotation) (scale * uv)` with
/// `R(r) (x, y) = (x cos r + y sin r, -x sin r + y cos r)`: the extension's
/// `translation * rotation * scale`, its rotation counter-clockwise as the
/// image is seen, which its worked example (offset (0, 1), rotation pi/2,
/// scale 1/2: the lower left quadrant turned) and three.js agree on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    pub offset: [f64; 2],
    pub rotation: f64,
    pub scale: [f64; 2],
}

impl UvTransform {
    pub const IDENTITY: Self = Self {
        offset: [0.0, 0.0],
        rotation: 0.0,
        scale: [1.0, 1.0],
    };

    /// `uv` transformed (exactly `uv` for the identity).
    ///
    /// ```text
    /// offset (0, 1), rotation pi/2, scale (0.5, 0.5): (1, 0) -> (0, 0.5)
    /// ```
    pub fn apply(&self, uv: [f64; 2]) -> [f64; 2] {
        if *self == Self::IDENTITY {
            return uv;
        }
        let (x, y) = (self.scale[0] * uv[0], self.scale[1] * uv[1]);
        let (sin, cos) = self.rotation.sin_cos();
        [
            self.offset[0] + x * cos + y * sin,
            self.offset[1] - x * sin + y * cos,
        ]
    }
}

impl Materials {
    /// The index in `out` of the vitrum material for a primitive's glTF
    /// material, made (and pushed) on first use, and the TEXCOORD set its
    /// texture reads.
    pub fn get(
        &mut self,
        a: &Asset,
        m: &::gltf::Material<'_>,
        prefix: &str,
        out: &mut Vec<Material>,
        notes: &mut Notes,
    ) -> Result<(usize, Option<TexCoords>), SceneError> {
        if let Some(&got) = self.made.get(&m.index()) {
            return Ok(got);
        }
        let name = match (m.index(), m.name()) {
            (None, _) => "default".to_string(),
            (Some(_), Some(n)) if !n.is_empty() => n.to_string(),
            (Some(i), _) => format!("materials[{i}]"),
        };
        let (mut material, set) = self.convert(a, m, notes)?;
        material.name = format!("{prefix}{name}");
        // A file placed twice shares its materials.
        let index = match out.iter().position(|o| *o == material) {
            Some(i) => i,
            None => {
                out.push(material);
                out.len() - 1
            }
        };
        self.made.insert(m.index(), (index, set));
        Ok((index, set))
    }

    fn convert(
        &mut self,
        a: &Asset,
        m: &::gltf::Material<'_>,
        notes: &mut Notes,
    ) -> Result<(Material, Option<TexCoords>), SceneError> {
        let at = match m.index() {
            Some(i) => format!("materials[{i}]"),
            None => "the default material".to_string(),
        };
        let label = match m.name() {
            Some(n) => format!("{at} \"{n}\""),
            None => at.clone(),
        };
        let pbr = m.pbr_metallic_roughness();
        let base = pbr.base_color_factor();
        let mut color = DVec3::ZERO;
        for (k, c) in base[..3].iter().enumerate() {
            color[k] = unit(
                a,
                &format!("{at}.pbrMetallicRoughness.baseColorFactor[{k}]"),
                *c,
            )?;
        }
        let metallic = unit(
            a,
            &format!("{at}.pbrMetallicRoughness.metallicFactor"),
            pbr.metallic_factor(),
        )?;
        let rough = unit(
            a,
            &format!("{at}.pbrMetallicRoughness.roughnessFactor"),
            pbr.roughness_factor(),
        )?;
        let transmission = match m.transmission() {
            Some(t) => {
                if t.transmission_texture().is_some() {
                    notes.feature(
                        "transmissionTexture",
                        &at,
                        "transmissionTexture is not supported: the transmissionFactor applies everywhere",
                    );
                }
                unit(
                    a,
                    &format!("{at}.extensions.KHR_materials_transmission.transmissionFactor"),
                    t.transmission_factor(),
                )?
            }
            None => 0.0,
        };
        let ior = match m.ior() {
            Some(x) => {
                let v = wide(x);
                if !(v == 0.0 || v >= 1.0) || !v.is_finite() {
                    return Err(a.error(
                        &format!("{at}.extensions.KHR_materials_ior.ior"),
                        format!("must be 0 or a finite number >= 1, got {v}"),
                    ));
                }
                Some(v)
            }
            None => None,
        };
        let dispersion = match m.extension_value("KHR_materials_dispersion") {
            Some(ext) => {
                let path = format!("{at}.extensions.KHR_materials_dispersion.dispersion");
                match ext.get("dispersion") {
                    None => 0.0,
                    Some(v) => match v.as_f64() {
                        Some(d) if d >= 0.0 && d.is_finite() => d,
                        _ => return Err(a.error(&path, format!("must be a number >= 0, got {v}"))),
                    },
                }
            }
            None => 0.0,
        };
        self.note_unmodelled(m, &at, metallic * (1.0 - rough), color, notes);

        // Reflectance at normal incidence: the dielectric's (the core's 0.04,
        // or from KHR_materials_ior; 1 for ior 0) mixed towards 1 by metallic.
        let f0_dielectric = match ior {
            None => F0_CORE,
            Some(0.0) => 1.0,
            Some(n) => ((n - 1.0) / (n + 1.0)).powi(2),
        };
        let f0 = f0_dielectric + (1.0 - f0_dielectric) * metallic;
        let ks = (1.0 - rough) * f0;
        let p = phong_exponent(rough);
        let glass = transmission * (1.0 - metallic);
        let ior_value = ior.unwrap_or(1.5);
        let mut material = Material {
            name: String::new(),
            color,
            kd: 1.0 - (1.0 - rough).powi(2) * f0,
            ks,
            p,
            ior: None,
            attenuation: None,
            absorption: None,
            abbe: None,
            texture: None,
            caustics: false,
        };
        if glass > 0.0 && ior_value != 0.0 {
            material.kd = 1.0 - glass;
            material.ior = Some(ior_value);
            material.abbe = (dispersion > 0.0).then(|| 20.0 / dispersion);
            if rough > 0.0 {
                notes.feature(
                    "rough transmission",
                    &at,
                    "rough transmission (frosted glass) is not modelled: the glass is clear, roughness only widens its highlight",
                );
            }
            if color != DVec3::ONE {
                notes.feature(
                    "tinted transmission",
                    &at,
                    "the base colour does not tint transmitted light in vitrum (only KHR_materials_volume's attenuation colours glass)",
                );
            }
            let volume = m.volume();
            material.absorption = self.absorption(a, &at, volume.as_ref())?;
            if volume.as_ref().is_none_or(|v| v.thickness_factor() <= 0.0) {
                notes.line(format!(
                    "{label} is thin-walled in glTF (transmission without KHR_materials_volume thickness): vitrum traces its mesh as a solid glass body"
                ));
            }
        }
        let set = match pbr.base_color_texture() {
            Some(info) => {
                material.texture = Some(self.texture(a, &info, base, notes)?);
                Some(match info.texture_transform() {
                    Some(t) => TexCoords {
                        set: t.tex_coord().unwrap_or(info.tex_coord()),
                        transform: UvTransform {
                            offset: t.offset().map(wide),
                            rotation: wide(t.rotation()),
                            scale: t.scale().map(wide),
                        },
                    },
                    None => TexCoords {
                        set: info.tex_coord(),
                        transform: UvTransform::IDENTITY,
                    },
                })
            }
            None => None,
        };
        Ok((material, set))
    }

    /// KHR_materials_volume's attenuation as Beer–Lambert absorption; `None`
    /// for an infinite (the default) distance.
    fn absorption(
        &self,
        a: &Asset,
        at: &str,
        volume: Option<&::gltf::material::Volume<'_>>,
    ) -> Result<Option<Absorption>, SceneError> {
        let Some(v) = volume else {
            return Ok(None);
        };
        let path = format!("{at}.extensions.KHR_materials_volume");
        let distance = wide(v.attenuation_distance());
        if distance.is_nan() || distance <= 0.0 {
            return Err(a.error(
                &format!("{path}.attenuationDistance"),
                format!("must be > 0, got {distance}"),
            ));
        }
        let mut color = DVec3::ZERO;
        for (k, c) in v.attenuation_color().iter().enumerate() {
            // vitrum's absorption colour is in (0, 1]: 0 (absorb everything
            // at once) becomes 1e-6.
            color[k] = unit(a, &format!("{path}.attenuationColor[{k}]"), *c)?.max(1e-6);
        }
        Ok(distance
            .is_finite()
            .then_some(Absorption { color, distance }))
    }

    /// One warning per glTF feature vitrum does not model.
    fn note_unmodelled(
        &self,
        m: &::gltf::Material<'_>,
        at: &str,
        // How much the metal reflects as a mirror: its colour shows there.
        metal_mirror: f64,
        color: DVec3,
        notes: &mut Notes,
    ) {
        use ::gltf::material::AlphaMode;
        if matches!(m.alpha_mode(), AlphaMode::Blend | AlphaMode::Mask) {
            notes.feature(
                "alpha",
                at,
                "alphaMode BLEND and MASK are not supported: surfaces are opaque (alpha ignored)",
            );
        }
        if m.emissive_factor() != [0.0; 3] || m.emissive_texture().is_some() {
            notes.feature(
                "emissive",
                at,
                "emission is not modelled: emissive surfaces neither glow nor light the scene",
            );
        }
        if m.normal_texture().is_some() {
            notes.feature(
                "normalTexture",
                at,
                "normalTexture is not supported: ignored",
            );
        }
        if m.occlusion_texture().is_some() {
            notes.feature(
                "occlusionTexture",
                at,
                "occlusionTexture is not supported: ignored",
            );
        }
        if m.pbr_metallic_roughness()
            .metallic_roughness_texture()
            .is_some()
        {
            notes.feature(
                "metallicRoughnessTexture",
                at,
                "metallicRoughnessTexture is not supported: the metallic and roughness factors apply everywhere",
            );
        }
        if metal_mirror > 0.0 && color != DVec3::ONE {
            notes.feature(
                "metal colour",
                at,
                "vitrum's mirror reflection is not tinted: a coloured metal reflects white",
            );
        }
    }

    /// The base colour texture: the image decoded, each texel linearised and
    /// multiplied by the base colour factor (docs/model.md §10.3).
    fn texture(
        &mut self,
        a: &Asset,
        info: &::gltf::texture::Info<'_>,
        factor: [f32; 4],
        notes: &mut Notes,
    ) -> Result<Texture, SceneError> {
        use ::gltf::texture::WrappingMode;
        let texture = info.texture();
        let sampler = texture.sampler();
        if sampler.wrap_s() != WrappingMode::Repeat || sampler.wrap_t() != WrappingMode::Repeat {
            notes.feature(
                "wrap",
                &format!("samplers[{}]", sampler.index().unwrap_or(0)),
                "sampler wrap modes CLAMP_TO_EDGE and MIRRORED_REPEAT are not supported: textures repeat",
            );
        }
        let image = texture.source();
        let index = image.index();
        let at_image = format!("images[{index}]");
        let path = match image.source() {
            ::gltf::image::Source::Uri { uri, .. } => match data::locate(uri, &a.base) {
                Ok(Location::File(p)) => Some(p),
                _ => None,
            },
            ::gltf::image::Source::View { .. } => None,
        }
        .unwrap_or_else(|| format!("{}#{at_image}", a.file.display()).into());
        let decoded = match self.images.get(&index) {
            Some(d) => d.clone(),
            None => {
                let d = Arc::new(decode(a, &image).map_err(|e| a.error(&at_image, e))?);
                self.images.insert(index, d.clone());
                d
            }
        };
        let f = DVec3::new(wide(factor[0]), wide(factor[1]), wide(factor[2]));
        let bake = |b: u8, f: f64| -> u8 {
            let v = srgb_to_linear(f64::from(b) / 255.0) * f;
            (255.0 * v.clamp(0.0, 1.0) + 0.5).floor() as u8
        };
        let texels = decoded
            .texels
            .iter()
            .map(|t| [bake(t[0], f.x), bake(t[1], f.y), bake(t[2], f.z)])
            .collect();
        Ok(Texture::Image {
            path,
            image: Arc::new(TextureImage {
                width: decoded.width,
                height: decoded.height,
                texels,
            }),
            repeat: DVec2::ONE,
        })
    }
}

/// An image's bytes decoded to RGB8 (PNG or JPEG, as glTF's core allows),
/// its size checked before decoding.
fn decode(a: &Asset, image: &::gltf::Image<'_>) -> Result<TextureImage, String> {
    let bytes: Vec<u8> = match image.source() {
        ::gltf::image::Source::View { view, .. } => data::view_bytes(&view, &a.buffers)?.to_vec(),
        ::gltf::image::Source::Uri { uri, .. } => match data::locate(uri, &a.base)? {
            Location::Inline(b) => b,
            Location::File(p) => data::read_file(&p, "image file")?,
        },
    };
    let reader = image::ImageReader::new(Cursor::new(&bytes))
        .with_guessed_format()
        .map_err(|e| format!("cannot read the image: {e}"))?;
    match reader.format() {
        Some(image::ImageFormat::Png | image::ImageFormat::Jpeg) => {}
        other => {
            return Err(format!(
                "the image is {}: glTF images are PNG or JPEG",
                other.map_or("of no format vitrum knows".to_string(), |f| format!(
                    "{f:?}"
                ))
            ));
        }
    }
    let (w, h) = reader
        .into_dimensions()
        .map_err(|e| format!("cannot decode the image: {e}"))?;
    if w == 0 || h == 0 || u64::from(w) * u64::from(h) > MAX_TEXELS {
        return Err(format!(
            "the image is {w}x{h}: textures must be non-empty and at most {MAX_TEXELS} texels"
        ));
    }
    let img = image::ImageReader::new(Cursor::new(&bytes))
        .with_guessed_format()
        .map_err(|e| format!("cannot read the image: {e}"))?
        .decode()
        .map_err(|e| format!("cannot decode the image: {e}"))?
        .to_rgb8();
    Ok(TextureImage {
        width: w,
        height: h,
        texels: img.pixels().map(|p| p.0).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roughness_maps_to_a_phong_exponent_in_1_to_10000() {
        assert_eq!(phong_exponent(0.0), 10000.0);
        assert_eq!(phong_exponent(1.0), 1.0);
        // r = 0.5: alpha = 0.25, 2 / 0.0625 - 2 = 30.
        assert_eq!(phong_exponent(0.5), 30.0);
    }

    #[test]
    fn srgb_decoding_is_the_iec_curve() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-15);
        assert!((srgb_to_linear(0.5) - 0.214_041_140_482_232_5).abs() < 1e-12);
    }
}
