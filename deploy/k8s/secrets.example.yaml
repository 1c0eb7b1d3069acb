# Shapes of the secrets the manifests use; NOT applied by kustomization.yaml. Create real ones with
# kubectl (README.md) so no secret value is ever committed.
apiVersion: v1
kind: Secret
metadata: {name: losae-tls, namespace: losae}
type: kubernetes.io/tls
stringData: {tls.crt: "<PEM>", tls.key: "<PEM>", ca.crt: "<PEM>"}
---
apiVersion: v1
kind: Secret
metadata: {name: losae-llm, namespace: losae}
stringData: {api-key: "<OpenAI API key>"}
---
apiVersion: v1
kind: Secret
metadata: {name: losae-robot-1, namespace: losae}
stringData: {username: "<robot user>", password: "<robot password>", robot-ca.pem: "<Boston Dynamics robot CA>"}
---
apiVersion: v1
kind: Secret
metadata: {name: losae-api-tokens, namespace: losae}
stringData: {tokens: "tablet:<at least 16 characters>\nops:<at least 16 characters>\nfleet:<at least 16 characters>\n"}
---
apiVersion: v1
kind: Secret
metadata: {name: losae-ops-token, namespace: losae}
stringData: {token: "<the ops token of losae-api-tokens, alone>"}
---
apiVersion: v1
kind: Secret
metadata: {name: losae-postgres, namespace: losae}
stringData: {password: "<the fleet database's password>"}
---
apiVersion: v1
kind: Secret
metadata: {name: losae-robot-2, namespace: losae}
stringData: {username: "<robot user>", password: "<robot password>", robot-ca.pem: "<Boston Dynamics robot CA>"}
---
apiVersion: v1
kind: Secret
metadata: {name: losae-fleet-token, namespace: losae}
stringData: {token: "<the fleet token of losae-api-tokens, alone>"}
