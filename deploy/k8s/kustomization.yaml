# kubectl apply -k deploy/k8s   (after creating the secrets, see deploy/k8s/README.md)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: losae
resources:
  - namespace.yaml
  - postgres.yaml
  - planning.yaml
  - reasoning.yaml
  - perception.yaml
  - orchestrator-robot-1.yaml
  - orchestrator-robot-2.yaml
  - fleet.yaml
  - refresh-robot-1.yaml
images:
  - name: losae
    newName: registry.example.farm/losae
    newTag: "0.1.0"
  - name: postgres
    newTag: "15-bookworm"
