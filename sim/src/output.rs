//! Output files: VTK XML PolyData (`.vtp`, appended raw binary) for particles and the boundary
//! mesh, a ParaView collection (`particles.pvd`), and `diagnostics.csv`.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use crate::geometry::{P2, V2};

/// One named point-data array.
#[derive(Debug, Clone, Copy)]
pub enum Field<'a> {
    /// A scalar per point.
    Scalar(&'a str, &'a [f64]),
    /// A 2D vector per point (written with a zero z component).
    Vector(&'a str, &'a [V2]),
}

/// Writes a `.vtp` file with `points`, optional triangles (`polys`) or one vertex cell per point,
/// and point data. Arrays are Float32/Int32, appended raw, little-endian.
pub fn write_vtp(
    path: &Path,
    points: &[P2],
    polys: Option<&[[u32; 3]]>,
    fields: &[Field],
) -> io::Result<()> {
    let n = points.len();
    let mut blobs: Vec<Vec<u8>> = Vec::new();
    let mut xml = String::new();
    let mut offset = 0usize;
    let mut array = |xml: &mut String,
                     blobs: &mut Vec<Vec<u8>>,
                     ty: &str,
                     name: &str,
                     comps: usize,
                     data: Vec<u8>| {
        xml.push_str(&format!(
            "        <DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"appended\" offset=\"{offset}\"/>\n"
        ));
        offset += 4 + data.len();
        blobs.push(data);
    };
    let f32s = |it: &mut dyn Iterator<Item = f64>| -> Vec<u8> {
        it.flat_map(|v| (v as f32).to_le_bytes()).collect()
    };
    let i32s = |it: &mut dyn Iterator<Item = u32>| -> Vec<u8> {
        it.flat_map(|v| (v as i32).to_le_bytes()).collect()
    };
    let ncells = polys.map_or(n, |p| p.len());
    xml.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\" header_type=\"UInt32\">\n  <PolyData>\n");
    if polys.is_some() {
        xml.push_str(&format!(
            "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{ncells}\">\n"
        ));
    } else {
        xml.push_str(&format!(
            "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
        ));
    }
    xml.push_str("      <PointData>\n");
    for f in fields {
        match f {
            Field::Scalar(name, d) => {
                let data = f32s(&mut d.iter().copied());
                array(&mut xml, &mut blobs, "Float32", name, 1, data);
            }
            Field::Vector(name, d) => {
                let data = f32s(&mut d.iter().flat_map(|v| [v.x, v.y, 0.0]));
                array(&mut xml, &mut blobs, "Float32", name, 3, data);
            }
        }
    }
    xml.push_str("      </PointData>\n      <Points>\n");
    let data = f32s(&mut points.iter().flat_map(|p| [p.x, p.y, 0.0]));
    array(&mut xml, &mut blobs, "Float32", "Points", 3, data);
    xml.push_str("      </Points>\n");
    let (tag, conn, offs): (&str, Vec<u8>, Vec<u8>) = match polys {
        Some(p) => (
            "Polys",
            i32s(&mut p.iter().flat_map(|t| t.iter().copied())),
            i32s(&mut (1..=p.len() as u32).map(|k| 3 * k)),
        ),
        None => ("Verts", i32s(&mut (0..n as u32)), i32s(&mut (1..=n as u32))),
    };
    xml.push_str(&format!("      <{tag}>\n"));
    array(&mut xml, &mut blobs, "Int32", "connectivity", 1, conn);
    array(&mut xml, &mut blobs, "Int32", "offsets", 1, offs);
    xml.push_str(&format!("      </{tag}>\n"));
    xml.push_str("    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _");
    let mut w = BufWriter::new(File::create(path)?);
    w.write_all(xml.as_bytes())?;
    for b in &blobs {
        w.write_all(&(b.len() as u32).to_le_bytes())?;
        w.write_all(b)?;
    }
    w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")?;
    w.flush()
}

/// Writes the ParaView collection of a particle series: `(time, file name)` pairs.
pub fn write_pvd(path: &Path, frames: &[(f64, String)]) -> io::Result<()> {
    let mut w = BufWriter::new(File::create(path)?);
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>"
    )?;
    for (t, f) in frames {
        writeln!(
            w,
            "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{f}\"/>"
        )?;
    }
    writeln!(w, "  </Collection>\n</VTKFile>")?;
    w.flush()
}

/// One row of `diagnostics.csv`.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Diagnostics {
    /// Simulated time (s).
    pub time: f64,
    /// Last time step (s).
    pub dt: f64,
    /// Steps so far.
    pub steps: usize,
    /// Density-solver iterations of the last step.
    pub density_iterations: usize,
    /// Divergence-solver iterations of the last step.
    pub divergence_iterations: usize,
    /// Mean of `max(ρ − ρ₀, 0)/ρ₀`.
    pub mean_density_error: f64,
    /// Max of `max(ρ − ρ₀, 0)/ρ₀`.
    pub max_density_error: f64,
    /// `Σ ½ m |v|²` (J per metre of depth).
    pub kinetic_energy: f64,
    /// `−Σ m g·x` (J per metre of depth).
    pub potential_energy: f64,
    /// Surge-front position `Z = front / a` (dam breaks; NaN otherwise).
    pub front: f64,
    /// Penetrations so far.
    pub penetrations: usize,
}

impl Diagnostics {
    /// The CSV header.
    pub const HEADER: &'static str = "time,dt,steps,density_iterations,divergence_iterations,mean_density_error,max_density_error,kinetic_energy,potential_energy,front,penetrations";

    /// The CSV row.
    pub fn row(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{}",
            self.time,
            self.dt,
            self.steps,
            self.density_iterations,
            self.divergence_iterations,
            self.mean_density_error,
            self.max_density_error,
            self.kinetic_energy,
            self.potential_energy,
            if self.front.is_finite() {
                self.front.to_string()
            } else {
                String::new()
            },
            self.penetrations
        )
    }
}

/// Parses a `diagnostics.csv` written by [`Diagnostics::row`].
pub fn read_diagnostics(text: &str) -> Vec<Diagnostics> {
    let f = |s: &str| s.parse::<f64>().unwrap_or(f64::NAN);
    let u = |s: &str| s.parse::<usize>().unwrap_or(0);
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c.len() == 11).then(|| Diagnostics {
                time: f(c[0]),
                dt: f(c[1]),
                steps: u(c[2]),
                density_iterations: u(c[3]),
                divergence_iterations: u(c[4]),
                mean_density_error: f(c[5]),
                max_density_error: f(c[6]),
                kinetic_energy: f(c[7]),
                potential_energy: f(c[8]),
                front: f(c[9]),
                penetrations: u(c[10]),
            })
        })
        .collect()
}
