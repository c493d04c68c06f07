//! `rosa certs`: a test certificate authority and node certificates for the secure bus.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

#[derive(Args)]
pub struct CertsArgs {
    /// Directory to write into (`ca.pem`, `ca-key.pem`, `<node>.pem`, `<node>-key.pem`).
    #[arg(long)]
    pub out: PathBuf,
    /// A node to make a certificate for (repeatable; default: every node rosa runs).
    #[arg(long = "node", value_name = "NAME")]
    pub nodes: Vec<String>,
    /// A host name or IP address the nodes' links use (repeatable; default: localhost,
    /// 127.0.0.1, ::1). zenoh checks it against the address a node connects to.
    #[arg(long = "host", value_name = "NAME")]
    pub hosts: Vec<String>,
    /// Days the certificates are valid.
    #[arg(long, default_value_t = 365)]
    pub days: u32,
}

pub fn run(args: CertsArgs) -> anyhow::Result<ExitCode> {
    use rosa_nodes::certificates::{NODES, Request, make};
    let nodes = if args.nodes.is_empty() {
        NODES.map(String::from).to_vec()
    } else {
        args.nodes
    };
    if let Some(n) = nodes.iter().find(|n| !plain_name(n)) {
        return Err(super::bad(format!(
            "--node {n}: a node name is letters, digits, - and _"
        )));
    }
    let hosts = if args.hosts.is_empty() {
        ["localhost", "127.0.0.1", "::1"].map(String::from).to_vec()
    } else {
        args.hosts
    };
    let request = Request {
        nodes: &nodes,
        hosts: &hosts,
        days: args.days.max(1),
    };
    let written = make(&args.out, &request).map_err(super::input)?;
    for file in &written {
        println!("{}", file.display());
    }
    eprintln!(
        "a test authority and {} node certificates in {} (valid {} days for {}); use them with --secure {}",
        nodes.len(),
        args.out.display(),
        request.days,
        hosts.join(", "),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn plain_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}
