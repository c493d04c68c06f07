//! A test certificate authority and one certificate per node for the secure bus profile
//! (`rosa certs`). Each node's certificate names it in its common name (the subject of the
//! access-control rules) and is valid for both ends of a TLS link, on the hosts given.
//! For trying the profile and for tests; a deployment takes its certificates from its own
//! authority, in the same layout.

use std::path::{Path, PathBuf};

use rcgen::{
    BasicConstraints, CertificateParams, DnType, ExtendedKeyUsagePurpose, IsCa, Issuer, KeyPair,
    KeyUsagePurpose, SanType,
};

/// The nodes rosa runs, as named in `config/secure/acl.json5`.
pub const NODES: [&str; 9] = [
    "adapter",
    "replay",
    "horizon",
    "optimizer",
    "recorder",
    "run",
    "study",
    "study-worker",
    "supervisor",
];

#[derive(Debug, thiserror::Error)]
pub enum CertificateError {
    #[error("{file}: cannot write: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("making the certificate of `{name}`: {reason}")]
    Make { name: String, reason: String },
    #[error("`{0}` is not a host name or IP address for a certificate")]
    Host(String),
}

/// What to make: the nodes' names, the hosts their links use, and for how long.
pub struct Request<'a> {
    pub nodes: &'a [String],
    pub hosts: &'a [String],
    pub days: u32,
}

/// Writes `ca.pem`, `ca-key.pem` and `<node>.pem`, `<node>-key.pem` for each node into
/// `dir` (created if needed; keys readable by the owner only); returns the files written.
pub fn make(dir: &Path, request: &Request) -> Result<Vec<PathBuf>, CertificateError> {
    let io = |file: &Path| {
        let file = file.display().to_string();
        move |source| CertificateError::Io { file, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let failed = |name: &str| {
        let name = name.to_owned();
        move |e: rcgen::Error| CertificateError::Make {
            name,
            reason: e.to_string(),
        }
    };
    let mut ca = CertificateParams::default();
    ca.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    ca.distinguished_name
        .push(DnType::CommonName, "rosa test certificate authority");
    ca.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    set_validity(&mut ca, request.days);
    let ca_key = KeyPair::generate().map_err(failed("ca"))?;
    let ca_cert = ca.self_signed(&ca_key).map_err(failed("ca"))?;
    let mut written = Vec::new();
    let mut write = |name: String, text: String, secret: bool| {
        let file = dir.join(name);
        write_file(&file, &text, secret).map_err(io(&file))?;
        written.push(file);
        Ok::<_, CertificateError>(())
    };
    write("ca.pem".into(), ca_cert.pem(), false)?;
    write("ca-key.pem".into(), ca_key.serialize_pem(), true)?;
    let issuer = Issuer::new(ca, ca_key);
    let sans = request
        .hosts
        .iter()
        .map(|h| san(h))
        .collect::<Result<Vec<_>, _>>()?;
    for node in request.nodes {
        let mut params = CertificateParams::default();
        params
            .distinguished_name
            .push(DnType::CommonName, node.as_str());
        params.subject_alt_names = sans.clone();
        params.key_usages = vec![
            KeyUsagePurpose::DigitalSignature,
            KeyUsagePurpose::KeyEncipherment,
        ];
        params.extended_key_usages = vec![
            ExtendedKeyUsagePurpose::ServerAuth,
            ExtendedKeyUsagePurpose::ClientAuth,
        ];
        params.use_authority_key_identifier_extension = true;
        set_validity(&mut params, request.days);
        let key = KeyPair::generate().map_err(failed(node))?;
        let cert = params.signed_by(&key, &issuer).map_err(failed(node))?;
        write(format!("{node}.pem"), cert.pem(), false)?;
        write(format!("{node}-key.pem"), key.serialize_pem(), true)?;
    }
    Ok(written)
}

fn san(host: &str) -> Result<SanType, CertificateError> {
    if let Ok(ip) = host.parse::<std::net::IpAddr>() {
        return Ok(SanType::IpAddress(ip));
    }
    host.to_owned()
        .try_into()
        .map(SanType::DnsName)
        .map_err(|_| CertificateError::Host(host.to_owned()))
}

/// Valid from yesterday (clocks differ a little) for `days` days.
fn set_validity(params: &mut CertificateParams, days: u32) {
    let today = jiff::Zoned::now().date();
    let at = |d: jiff::civil::Date| {
        rcgen::date_time_ymd(i32::from(d.year()), d.month() as u8, d.day() as u8)
    };
    let until = today
        .checked_add(jiff::Span::new().days(i64::from(days)))
        .unwrap_or(today);
    params.not_before = at(today.yesterday().unwrap_or(today));
    params.not_after = at(until);
}

fn write_file(file: &Path, text: &str, secret: bool) -> std::io::Result<()> {
    use std::io::Write;
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create(true).truncate(true);
    #[cfg(unix)]
    if secret {
        use std::os::unix::fs::OpenOptionsExt;
        options.mode(0o600);
    }
    options.open(file)?.write_all(text.as_bytes())
}
