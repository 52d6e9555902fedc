<?xml version="1.0" encoding="UTF-8"?>
<!-- fieldsim DDS Security: authentication, access control and encryption
     with the plugins that ship with Cyclone DDS (found in the library's own
     directory, so no <Library> elements). Only this section: combine it
     with the transport configuration of the host,
       CYCLONEDDS_URI="file://$PWD/config/cyclonedds.xml,file://$PWD/config/cyclonedds-secure.xml"
     (one host) or with cyclonedds-lan.xml (a LAN), and say which identity
     this process is:
       FIELDSIM_PKI=/path/to/pki      made by scripts/make-pki.sh
       FIELDSIM_IDENTITY=operator     the NAME of NAME.pem / NAME.key there
     Step by step: docs/dds.md, "DDS Security". -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <Security>
      <Authentication>
        <IdentityCA>file:${FIELDSIM_PKI}/ca.pem</IdentityCA>
        <IdentityCertificate>file:${FIELDSIM_PKI}/${FIELDSIM_IDENTITY}.pem</IdentityCertificate>
        <PrivateKey>file:${FIELDSIM_PKI}/${FIELDSIM_IDENTITY}.key</PrivateKey>
      </Authentication>
      <AccessControl>
        <PermissionsCA>file:${FIELDSIM_PKI}/ca.pem</PermissionsCA>
        <Governance>file:${FIELDSIM_PKI}/governance.p7s</Governance>
        <Permissions>file:${FIELDSIM_PKI}/permissions.p7s</Permissions>
      </AccessControl>
    </Security>
  </Domain>
</CycloneDDS>
